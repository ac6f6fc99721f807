"""Independent reference computations for the tests.

Written from the textbook closed forms (Wolf, Dewitt & Wilkinson, "Elements of
Photogrammetry", eq. C-33 for the omega-phi-kappa matrix), not from photolib's code,
so that a test comparing the two can fail.
"""

import numpy as np
from scipy.optimize import least_squares


def rotation_closed_form(omega, phi, kappa):
    """M for angles in radians, element by element."""
    so, co = np.sin(omega), np.cos(omega)
    sp, cp = np.sin(phi), np.cos(phi)
    sk, ck = np.sin(kappa), np.cos(kappa)
    return np.array(
        [
            [cp * ck, so * sp * ck + co * sk, -co * sp * ck + so * sk],
            [-cp * sk, -so * sp * sk + co * ck, co * sp * sk + so * ck],
            [sp, -so * cp, co * cp],
        ]
    )


def project(cam, eo, ground):
    """Collinearity: cam = (x0, y0, f) mm; eo = (omega, phi, kappa [rad], X0, Y0, Z0 [m])."""
    x0, y0, f = cam
    M = rotation_closed_form(*eo[:3])
    d = np.asarray(ground, float) - np.asarray(eo[3:])
    u, v, w = d @ M.T[:, 0], d @ M.T[:, 1], d @ M.T[:, 2]
    return np.stack([x0 - f * u / w, y0 - f * v / w], axis=-1)


def intersect_lsq(cams, eos, xy, start):
    """Least-squares intersection with scipy's trust-region solver (no photolib)."""
    xy = np.asarray(xy, float)

    def resid(X):
        return np.concatenate([project(c, e, X) - o for c, e, o in zip(cams, eos, xy)])

    sol = least_squares(resid, np.asarray(start, float), xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return sol.x
