"""scripts/rust_module_cycles.py: the `use` cycle check `make lint` runs on the core."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parents[2] / "scripts" / "rust_module_cycles.py"
CORE = Path(__file__).parents[2] / "crates" / "sketchpose-core" / "src"


def _check(src: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), str(src)], capture_output=True, text=True)


def _tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def test_the_core_has_no_module_cycle() -> None:
    result = _check(CORE)
    assert result.returncode == 0, result.stdout


def test_a_planted_cycle_between_siblings_fails(tmp_path: Path) -> None:
    src = _tree(
        tmp_path,
        {
            "lib.rs": "mod ik;\nmod camera;\n",
            "camera.rs": "pub struct Camera;\n",
            "ik/mod.rs": "mod a;\nmod b;\n",
            "ik/a.rs": "use super::b::B;\nuse crate::camera::Camera;\npub struct A;\n",
            "ik/b.rs": "use super::{a::A, c};\npub struct B;\n",
        },
    )
    result = _check(src)
    assert result.returncode == 1
    assert "ik::a -> ik::b -> ik::a" in result.stdout


def test_a_cycle_through_a_parent_that_re_exports_fails(tmp_path: Path) -> None:
    # solve uses ik, which holds (and re-exports) method, which uses solve: the old Method.
    src = _tree(
        tmp_path,
        {
            "lib.rs": "mod ik;\nmod solve;\n",
            "solve.rs": "use crate::ik::{Chain, Method};\n",
            "ik/mod.rs": "mod method;\npub use method::Method;\npub struct Chain;\n",
            "ik/method.rs": "use crate::solve::Request;\n",
        },
    )
    result = _check(src)
    assert result.returncode == 1
    assert "ik -> ik::method -> solve -> ik" in result.stdout


def test_uses_of_an_ancestor_and_one_way_uses_pass(tmp_path: Path) -> None:
    src = _tree(
        tmp_path,
        {
            "lib.rs": "mod ik;\nmod camera;\n",
            "camera.rs": "pub struct Camera;\n",
            "ik/mod.rs": "mod a;\npub struct Options;\nuse crate::camera::Camera;\n",
            "ik/a.rs": "use super::Options;\nuse crate::ik::Options as O;\nuse crate::camera::Camera;\n",
        },
    )
    assert _check(src).returncode == 0
