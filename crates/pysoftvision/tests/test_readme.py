"""The README's Python example runs as written (docs that run)."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[3] / "README.md"


def test_readme_python_example_runs(capsys):
    text = README.read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no ```python block"
    for block in blocks:
        exec(compile(block, str(README), "exec"), {})
    out = capsys.readouterr().out.splitlines()
    # The tracker found the ball within a pixel of the truth, and one circle came back.
    found, dx = out[0].split()
    assert found == "True" and abs(float(dx)) < 1.0
    assert "Circle" in out[1]
