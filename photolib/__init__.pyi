# ruff: noqa: I001 (grouped by topic, in the order of the README, not alphabetically)
"""The public API of photolib, as type checkers and the lazy loader of ``photolib/__init__.py`` read it.

Each line says which module a public name comes from; ``import photolib`` imports a module only
when one of its names is first used (SPEC 1, lazy loading).
"""

# errors: every exception photolib raises
from .errors import (
    BehindCameraError,
    ConvergenceError,
    CriticalConfigurationError,
    DemError,
    DemFileNotFoundError,
    DistortionFoldError,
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
from .rotation import R1, R2, R3, angles_from_matrix, rotation_matrix
from .orientation import Camera, Photo
from .sensor import Sensor, fiducial_transformation

# lens distortion: real cameras (one module per model, one interface)
from .distortion import LensKind, LensModel, PixelGeometry, UndistortResult
from .brown import BrownConrady, Perspective, from_opensfm, to_opensfm
from .rational import RationalModel
from .fisheye import FisheyeModel
from .radial_table import RadialTable
from .lenses import LENS_MODELS, lens_model, lens_model_from_dict
from .camera_matrix import camera_from_matrix

# collinearity equations (generated partials), DLT
from .collinearity import (
    collinearity,
    depth,
    eop_jacobian,
    ground_jacobian,
    image_ray,
    inverse_collinearity,
    ray_point_at_height,
)
from .dlt import DltParameters, dlt_design_matrix, dlt_from_orientation, dlt_intersection, dlt_projection

# space intersection and its precision
from .parallax import parallax_applicable, parallax_initial_values
from .intersection import collinearity_intersection
from .precision import error_ellipsoid, minimal_detectable_blunder, normal_case_precision, prior_covariance

# resection and rectification from ground control points (exercise 5.3)
from .homography import projective_transformation, relief_displacement_error
from .dlt_resection import decompose_dlt, dlt_resection
from .resection import similarity_initial_values, space_resection
from .robust import data_snooping, ransac_resection
from .comparison import compare_orientation

# terrain, rasters and files
from .grid import Georeference
from .dem import DEM
from .demfile import read_dem
from .rasterfile import (
    ImageHeader,
    image_header,
    read_geotiff,
    read_image,
    read_world_file,
    world_file_path,
    write_geotiff,
    write_image,
)
from .io import Project, load_project

# monoplotting, rectification, orthophoto
from .monoplot import lecture_convergence_factor, monoplot, monoplot_lecture, monoplot_robust
from .kernels import RESAMPLING, resample
from .gridmap import CODES
from .rectify import (
    image_footprint,
    nominal_gsd,
    rectification_homography,
    rectify_image_space,
    rectify_object_space,
    relief_displacement,
)
from .rectify_control import rectify_with_dlt, rectify_with_homography
from .visibility import hidden_from_camera
from .ortho import orthophoto
from .mosaic import mosaic, ortho_difference

# automatic tie points between real photos
from .tiepoints import find_tie_points, intersect_tracks, write_tie_points

__version__: str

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
    "DistortionFoldError",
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
    # lens distortion
    "LensKind",
    "LensModel",
    "PixelGeometry",
    "UndistortResult",
    "BrownConrady",
    "Perspective",
    "from_opensfm",
    "to_opensfm",
    "RationalModel",
    "FisheyeModel",
    "RadialTable",
    "LENS_MODELS",
    "lens_model",
    "lens_model_from_dict",
    "camera_from_matrix",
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
    "image_header",
    "ImageHeader",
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
