"""What the command line guarantees, checked on every command of ``photolib.cli.COMMANDS``.

Every command has an example run below (a new command must add one, or its test fails). For each
command that writes files (its :attr:`~photolib.cli.common.Command.files` name outputs), every
output named as each input, as another output, through a link to an input, a read-only file, a
directory at the output or at its world file, and a missing folder are refused with exit 2 and a
plain message, before any work, with every file of the folder byte-identical; and a run that fails
when it moves its outputs into place leaves the earlier outputs byte-identical.
"""

import os

import numpy as np
import pytest
from cli_run import run

from photolib.cli import COMMANDS, build_parser
from photolib.collinearity import collinearity
from photolib.io import load_project
from photolib.outputs import AtomicOutputs, has_world_file, world_file_path
from photolib.rasterfile import write_image
from photolib.workbook.datasets import data_path
from photolib.workbook.scene import load_scene

SCENE = ["{d}/scene.json"]
IMAGES = {"the image of photo '1'": "{d}/photo_1.tif", "the image of photo '2'": "{d}/photo_2.tif"}
PHOTO_1 = ["--photo", "1", "--image", "{d}/photo_1.tif"]

#: An example run of every command (``{d}``: the folder of the inputs), and the inputs only the
#: command finds (match's and mosaic's images). Outputs: the options that ``files`` names.
EXAMPLES = {
    "intersect": (["intersect", "{d}/lecture5.json"], {}),
    "monoplot": (["monoplot", "{d}/lecture5.json", "--photo", "1", "--dem", "{d}/dem.tif"], {}),
    "resect": (["resect", "{d}/lecture5.json", "--photo", "1", "--gcps", "{d}/gcps.csv"], {}),
    "rectify": (
        [
            "rectify",
            *SCENE,
            *PHOTO_1,
            "--dem",
            "{d}/dem.tif",
            "--gsd",
            "25",
            "--out",
            "{d}/r.tif",
            "--mask",
            "{d}/rm.tif",
        ],
        {},
    ),
    "ortho": (
        [
            "ortho",
            *SCENE,
            *PHOTO_1,
            "--dem",
            "{d}/dem.tif",
            "--gsd",
            "25",
            "--out",
            "{d}/o.tif",
            "--mask",
            "{d}/om.tif",
        ],
        {},
    ),
    "match": (
        ["match", *SCENE, "--images", "{d}", "--photos", "1", "2", "--upsampling", "1", "--out", "{d}/t.json"],
        IMAGES,
    ),
    "mosaic": (
        ["mosaic", *SCENE, "--images", "{d}", "--photos", "1", "2", "--dem", "{d}/dem.tif", "--gsd", "25"]
        + ["--out", "{d}/m.tif", "--source", "{d}/ms.tif"],
        IMAGES,
    ),
    "import": (["import", "{d}/reconstruction.json", "--out", "{d}/p.json"], {}),
}

#: More runs of a command, for inputs the first does not have.
MORE = [
    ["rectify", *SCENE, *PHOTO_1, "--model", "dlt", "--gcps", "{d}/gcps.csv", "--height", "150"]
    + ["--gsd", "25", "--out", "{d}/r.tif"],
    [
        "rectify",
        *SCENE,
        *PHOTO_1,
        "--model",
        "homography",
        "--gcps",
        "{d}/gcps.csv",
        "--gsd",
        "25",
        "--out",
        "{d}/r.tif",
    ],
]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The inputs of the examples in a folder: scene photos 1 and 2, the DEM, the project files, GCPs of photo 1."""
    d = tmp_path_factory.mktemp("inputs")
    for pid in ("1", "2"):
        write_image(d / f"photo_{pid}.tif", load_scene(pid, cache=False).image)
    for name in ("scene.json", "lecture5.json"):
        (d / name).write_text(data_path(name).read_text())
    (d / "dem.tif").write_bytes(data_path("terrain_dem.tif").read_bytes())
    (d / "reconstruction.json").write_bytes(data_path("odm/opensfm/reconstruction.json").read_bytes())
    photo = load_project(data_path("scene.json")).photo("1")
    rng = np.random.default_rng(5)
    ground = np.column_stack([rng.uniform(700, 1500, 8), rng.uniform(500, 1200, 8), rng.uniform(100, 300, 8)])
    xy = collinearity(photo, ground)
    rows = [f"g{k},{x:.6f},{y:.6f},{X:.4f},{Y:.4f},{Z:.4f}" for k, ((x, y), (X, Y, Z)) in enumerate(zip(xy, ground))]
    (d / "gcps.csv").write_text("point,x,y,X,Y,Z\n" + "\n".join(rows) + "\n")
    return d


@pytest.fixture
def folder(inputs, tmp_path):
    """A fresh copy of the inputs."""
    for p in inputs.iterdir():
        (tmp_path / p.name).write_bytes(p.read_bytes())
    return tmp_path


def snapshot(d):
    """Every file of the folder, with its bytes (directories as None): what a refused run must not change."""
    return {p.name: (None if p.is_dir() else p.read_bytes()) for p in sorted(d.iterdir())}


def argv_of(template, d):
    return [a.replace("{d}", str(d)) for a in template]


def files_of(argv):
    """(inputs, outputs) of a run, as the command declares them."""
    args = build_parser().parse_args(argv)
    inputs, outputs = COMMANDS[args.command].files(args)
    return {k: v for k, v in inputs.items() if v}, {k: v for k, v in outputs.items() if v}


def with_output(argv, option, path):
    """``argv`` with the value of the output ``option`` replaced by ``path``."""
    k = argv.index(option)
    return [*argv[: k + 1], str(path), *argv[k + 2 :]]


def refused(argv, d, message):
    before = snapshot(d)
    code, out, err = run(argv)
    assert code == 2, (argv, out, err)
    assert err.startswith("error: ") and "Traceback" not in err and len(err.strip().splitlines()) <= 2, err
    assert message in err, err
    assert out == "" and snapshot(d) == before, argv


def writers():
    return [name for name in COMMANDS if files_of(argv_of(EXAMPLES[name][0], "/d"))[1]]


def test_every_command_has_an_example_run():
    assert set(EXAMPLES) == set(COMMANDS), "add an example run of the new command to EXAMPLES"
    assert set(writers()) == {"rectify", "ortho", "match", "mosaic", "import"}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_the_example_runs_and_writes_only_its_outputs(name, folder):
    template, _ = EXAMPLES[name]
    argv = argv_of(template, folder)
    before = set(snapshot(folder))
    code, out, err = run(argv)
    assert code in (0, 1) and "Traceback" not in err, err
    outputs = files_of(argv)[1].values()
    made = {os.path.basename(p) for p in outputs} | {world_file_path(p).name for p in outputs if has_world_file(p)}
    assert set(snapshot(folder)) == before | made


def _cases(name):
    template, found = EXAMPLES[name]
    runs = [template] + [m for m in MORE if m[0] == name]
    for t in runs:
        ins, outs = files_of(argv_of(t, "{d}"))
        for option in outs:
            for what, path in [*ins.items(), *found.items()]:
                yield pytest.param(t, option, path, what, id=f"{name}-{option}-as-{os.path.basename(path)}")


@pytest.mark.parametrize("template, option, path, what", [c for n in sorted(COMMANDS) for c in _cases(n)])
def test_an_output_named_as_an_input_is_refused(folder, template, option, path, what):
    argv = argv_of(template, folder)
    raster = has_world_file(argv[argv.index(option) + 1])
    argv = with_output(argv, option, path.replace("{d}", str(folder)))
    if raster and not has_world_file(path):  # a GeoTIFF output named as the project file or a CSV
        refused(argv, folder, "must be a GeoTIFF file name ending in .tif")
    else:
        refused(argv, folder, f"{option} is the same file as {what}")


@pytest.mark.parametrize("name", ["rectify", "ortho", "match", "mosaic"])
def test_an_output_through_a_link_or_a_hard_link_to_an_input_is_refused(folder, name):
    argv = argv_of(EXAMPLES[name][0], folder)
    os.symlink(folder / "scene.json", folder / "link.tif")
    os.link(folder / "photo_1.tif", folder / "hard.tif")
    refused(with_output(argv, "--out", folder / "link.tif"), folder, "--out is the same file as the project file")
    refused(with_output(argv, "--out", folder / "hard.tif"), folder, "is the same file as")


@pytest.mark.parametrize("name", ["rectify", "ortho", "mosaic"])
def test_two_outputs_that_are_one_file_are_refused(folder, name):
    argv = argv_of(EXAMPLES[name][0], folder)
    outs = list(files_of(argv)[1])
    assert len(outs) == 2
    refused(with_output(argv, outs[1], argv[argv.index(outs[0]) + 1]), folder, "are the same file")


def _output_cases():
    for name in writers():
        for option in files_of(argv_of(EXAMPLES[name][0], "/d"))[1]:
            yield pytest.param(name, option, id=f"{name}-{option}")


@pytest.mark.parametrize("name, option", list(_output_cases()))
def test_an_output_that_cannot_be_replaced_is_refused_before_any_work(folder, name, option):
    argv = argv_of(EXAMPLES[name][0], folder)
    target = argv[argv.index(option) + 1]
    world = world_file_path(target) if has_world_file(target) else None
    with open(target, "w") as fh:  # an earlier output, read-only
        fh.write("earlier")
    os.chmod(target, 0o444)
    refused(argv, folder, "it is read-only")
    os.chmod(target, 0o644)
    if world is not None:
        world.mkdir()
        refused(argv, folder, f"cannot write the world file of {option}")
        world.rmdir()
    os.remove(target)
    os.mkdir(target)
    refused(argv, folder, "it exists and is a directory")
    os.rmdir(target)
    refused(with_output(argv, option, folder / "missing" / os.path.basename(target)), folder, "does not exist")


@pytest.mark.parametrize("name", sorted(["rectify", "ortho", "match", "mosaic"]))
def test_a_run_that_fails_as_it_moves_its_outputs_leaves_the_earlier_ones(folder, name, monkeypatch):
    """The last step of every writer fails (the disk is full): every earlier output stays byte-identical,
    which holds only if the command writes all its outputs through AtomicOutputs."""
    argv = argv_of(EXAMPLES[name][0], folder)
    for path in files_of(argv)[1].values():
        for p in [path, *([world_file_path(path)] if has_world_file(path) else [])]:
            with open(p, "w") as fh:
                fh.write(f"earlier {os.path.basename(p)}")

    def full(self):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(AtomicOutputs, "commit", full)
    refused(argv, folder, "No space left on device")
