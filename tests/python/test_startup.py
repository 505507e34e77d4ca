"""What each way in loads: the package and the command line import only what they use."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import sketchpose as sp
from sketchpose import cli

HEAVY = ("numpy", "scipy", "pydantic", "matplotlib", "PIL", "fastapi", "uvicorn", "pygltflib")


def loaded_after(code: str) -> set[str]:
    """The heavy libraries and sketchpose modules a fresh interpreter holds after ``code``."""
    probe = (
        "import sys\n"
        f"{code}\n"
        "import json\n"
        "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules if m.split('.')[0] in "
        f"{HEAVY!r}}} | {{m for m in sys.modules if m.startswith('sketchpose.')}})))"
    )
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return set(json.loads(r.stdout.splitlines()[-1]))


def run_cli(*argv: str) -> str:
    return f"from sketchpose import cli\ntry:\n    cli.main({list(argv)!r})\nexcept SystemExit:\n    pass"


def test_importing_the_package_loads_nothing_heavy() -> None:
    assert loaded_after("import sketchpose") == set()


def test_building_the_parser_loads_no_command() -> None:
    assert loaded_after("from sketchpose import cli; cli.build_parser()") == {
        "sketchpose.cli",
        "sketchpose.errors",
    }


# (the help of `actor` and `eval mocap` lists choices that their modules define: it loads them)
@pytest.mark.parametrize("argv", [("--version",), ("--help",), ("pose", "--help"), ("pose",)])
def test_version_help_and_usage_errors_load_no_numpy(argv: tuple[str, ...]) -> None:
    assert not loaded_after(run_cli(*argv)) & set(HEAVY)


def test_pose_loads_no_scipy_matplotlib_or_server(tmp_path) -> None:
    request = sp.demo.DEMO_DIR / "request.json"
    loaded = loaded_after(run_cli("pose", str(request), "-o", str(tmp_path)))
    assert (tmp_path / "overlay.png").is_file()
    assert {"numpy", "PIL", "pydantic"} <= loaded
    assert not loaded & {"scipy", "matplotlib", "fastapi", "sketchpose.server", "sketchpose.rigs"}


def test_every_public_name_imports_and_is_the_defining_modules() -> None:
    import importlib

    for name in sp.__all__:
        value = getattr(importlib.import_module("sketchpose"), name)
        module = importlib.import_module(sp._MODULE_OF[name], "sketchpose")
        assert value is getattr(module, name), name
    assert set(sp.__all__) == set(sp._MODULE_OF)
    assert sp.__version__ == importlib.import_module("sketchpose._native").__version__


def test_submodules_are_attributes_and_unknown_names_are_not() -> None:
    assert sp.demo.demo_request is sp.demo_request
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        sp.nothing  # noqa: B018


def test_the_parsers_deferred_choices_are_the_modules_own(capsys) -> None:
    from sketchpose.evaluate import MARK_SETS
    from sketchpose.evaluate.mocap import CAMERAS
    from sketchpose.rigs import UNITS
    from sketchpose.rigs.export import FORMATS

    assert tuple(cli.CAMERAS) == tuple(CAMERAS) and tuple(cli.UNITS) == tuple(UNITS)
    assert tuple(cli.FORMATS) == tuple(FORMATS) and tuple(cli.MARK_SETS) == tuple(MARK_SETS)
    # the --marks help spells the sets out (reading them would load the evaluation)
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(["eval", "mocap", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert f"--marks MARKS mark sets, comma-separated: {', '.join(MARK_SETS)} (default" in help_text
