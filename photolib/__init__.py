"""photolib: analytical photogrammetry, chapter 5 (space intersection).

The public API: everything a notebook or a script needs is importable from here,
``from photolib import Camera, Photo, collinearity_intersection``. Each name lives in exactly
one module (named in the groups below); the modules themselves stay importable for the details
(result classes, constants). The teaching helpers (datasets, synthetic scenes, self-checks) are
in :mod:`photolib.workbook`; the command line is :mod:`photolib.cli`.

>>> import photolib
>>> photolib.rotation_matrix(0, 0, 0, unit="deg").tolist()
[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
"""

# errors: every exception photolib raises
from .errors import (
    BehindCameraError,
    ConvergenceError,
    CriticalConfigurationError,
    DemError,
    DemFileNotFoundError,
    GeometryError,
    ImageFileError,
    ImageSizeError,
    InputError,
    InsufficientControlError,
    MemoryBudgetError,
    OutsideDemError,
    ParallelRaysError,
    PhotolibError,
    PlausibilityWarning,
    ProjectFileError,
    RasterFormatError,
    SingularSystemError,
    ZeroParallaxError,
)

# rotation, orientation, sensor: the camera and its attitude
from .rotation import R1, R2, R3, angles_from_matrix, rotation_matrix  # isort: skip
from .orientation import Camera, Photo  # isort: skip
from .sensor import Sensor, fiducial_transformation  # isort: skip

# collinearity equations (generated partials), DLT
from .collinearity import (  # isort: skip
    collinearity,
    depth,
    eop_jacobian,
    ground_jacobian,
    image_ray,
    inverse_collinearity,
    ray_point_at_height,
)
from .dlt import DltParameters, dlt_design_matrix, dlt_from_orientation, dlt_intersection, dlt_projection  # isort: skip

# space intersection and its precision
from .parallax import parallax_applicable, parallax_initial_values  # isort: skip
from .intersection import collinearity_intersection  # isort: skip
from .precision import error_ellipsoid, minimal_detectable_blunder, normal_case_precision, prior_covariance  # isort: skip

# resection and rectification from ground control points (exercise 5.3)
from .homography import projective_transformation, relief_displacement_error  # isort: skip
from .dlt_resection import decompose_dlt, dlt_resection  # isort: skip
from .resection import similarity_initial_values, space_resection  # isort: skip
from .robust import data_snooping, ransac_resection  # isort: skip
from .comparison import compare_orientation  # isort: skip

# terrain, rasters and files
from .grid import Georeference  # isort: skip
from .dem import DEM  # isort: skip
from .demfile import read_dem  # isort: skip
from .rasterfile import read_geotiff, read_image, read_world_file, world_file_path, write_geotiff, write_image  # isort: skip
from .io import Project, load_project  # isort: skip

# monoplotting, rectification, orthophoto
from .monoplot import lecture_convergence_factor, monoplot, monoplot_lecture, monoplot_robust  # isort: skip
from .kernels import RESAMPLING, resample  # isort: skip
from .gridmap import CODES  # isort: skip
from .rectify import (  # isort: skip
    image_footprint,
    nominal_gsd,
    rectification_homography,
    rectify_image_space,
    rectify_object_space,
    relief_displacement,
)
from .rectify_control import rectify_with_dlt, rectify_with_homography  # isort: skip
from .visibility import hidden_from_camera  # isort: skip
from .ortho import orthophoto  # isort: skip
from .mosaic import mosaic, ortho_difference  # isort: skip

# automatic tie points between real photos
from .tiepoints import find_tie_points, intersect_tracks, write_tie_points  # isort: skip

__version__ = "0.1.0"

__all__ = [
    # errors
    "PhotolibError",
    "InputError",
    "ProjectFileError",
    "GeometryError",
    "ParallelRaysError",
    "BehindCameraError",
    "ZeroParallaxError",
    "SingularSystemError",
    "ConvergenceError",
    "DemError",
    "OutsideDemError",
    "DemFileNotFoundError",
    "RasterFormatError",
    "CriticalConfigurationError",
    "InsufficientControlError",
    "ImageSizeError",
    "ImageFileError",
    "MemoryBudgetError",
    "PlausibilityWarning",
    # camera
    "R1",
    "R2",
    "R3",
    "rotation_matrix",
    "angles_from_matrix",
    "Camera",
    "Photo",
    "Sensor",
    "fiducial_transformation",
    # collinearity, DLT
    "collinearity",
    "inverse_collinearity",
    "depth",
    "image_ray",
    "ray_point_at_height",
    "ground_jacobian",
    "eop_jacobian",
    "DltParameters",
    "dlt_from_orientation",
    "dlt_projection",
    "dlt_design_matrix",
    "dlt_intersection",
    # intersection, precision
    "parallax_initial_values",
    "parallax_applicable",
    "collinearity_intersection",
    "error_ellipsoid",
    "prior_covariance",
    "minimal_detectable_blunder",
    "normal_case_precision",
    # resection, control
    "projective_transformation",
    "relief_displacement_error",
    "dlt_resection",
    "decompose_dlt",
    "similarity_initial_values",
    "space_resection",
    "data_snooping",
    "ransac_resection",
    "compare_orientation",
    # terrain, rasters, files
    "DEM",
    "read_dem",
    "Georeference",
    "read_image",
    "write_image",
    "read_geotiff",
    "write_geotiff",
    "read_world_file",
    "world_file_path",
    "Project",
    "load_project",
    # monoplotting, rectification, orthophoto
    "monoplot",
    "monoplot_lecture",
    "monoplot_robust",
    "lecture_convergence_factor",
    "RESAMPLING",
    "CODES",
    "nominal_gsd",
    "relief_displacement",
    "rectification_homography",
    "image_footprint",
    "resample",
    "rectify_image_space",
    "rectify_object_space",
    "rectify_with_homography",
    "rectify_with_dlt",
    "orthophoto",
    "mosaic",
    "ortho_difference",
    # tie points
    "find_tie_points",
    "intersect_tracks",
    "write_tie_points",
    "hidden_from_camera",
]
