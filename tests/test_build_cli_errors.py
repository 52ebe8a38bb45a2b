"""`python -m fmikit.build` on a spec it cannot build: exit code 1 and one line naming the spec and the cause,
never a traceback."""
import subprocess
import sys

import pytest

CASES = {
    "syntax": ("```python\nx = 1\n", "bad_syntax.py:1: invalid syntax"),
    "raises": ("raise RuntimeError('boom at import')\n", "importing 'raises' raised RuntimeError: boom at import"),
    "nospec": ("SPEC = 42\n", "raises.SPEC is not an fmikit.spec.FmuSpec (got int)"),
}


def _build(cwd, ref, *extra):
    return subprocess.run([sys.executable, "-m", "fmikit.build", ref, "--out", "out", *extra], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("case", sorted(CASES))
def test_unbuildable_spec_is_one_line(tmp_path, case):
    source, expected = CASES[case]
    module = {"syntax": "bad_syntax", "raises": "raises", "nospec": "raises"}[case]
    (tmp_path / f"{module}.py").write_text(source)
    r = _build(tmp_path, f"{module}:SPEC")
    assert r.returncode == 1
    assert "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("error: spec ") and expected in r.stderr, r.stderr


def test_spec_in_a_namespace_package_is_refused_with_the_mend(tmp_path):
    (tmp_path / "models").mkdir()      # no __init__.py
    (tmp_path / "models" / "room.py").write_text(
        "from fmikit.spec import FmuSpec, Output\n"
        "class M:\n    def outputs(self, t, u):\n        return (1.0,)\n"
        "SPEC = FmuSpec('NsRoom', model=lambda p: M(), outputs=[Output('y')], advance=None)\n")
    r = _build(tmp_path, "models.room:SPEC", "--platforms", "host")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "'models' is a namespace package" in r.stderr and "add an __init__.py" in r.stderr
    (tmp_path / "models" / "__init__.py").write_text("")
    r = _build(tmp_path, "models.room:SPEC", "--platforms", "host")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "NsRoom.fmu").is_file()
