"""The README's PettingZoo example, run as it is printed, prints the figure the README states."""

import contextlib
import io
import re
from pathlib import Path

import pytest

pytest.importorskip("pettingzoo")

README = Path(__file__).resolve().parents[1] / "README.md"


def _example_and_figure():
    text = README.read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "def contacts(" in b]
    assert len(blocks) == 1, "the README has one example that defines contacts()"
    figure = re.search(r"\(Seed 1 prints (\d+) and (\d+)", text)
    assert figure, "the README states what seed 1 prints"
    return blocks[0], (int(figure[1]), int(figure[2]))


def test_the_readmes_pettingzoo_example_prints_the_readmes_figure():
    code, (paper, straight) = _example_and_figure()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, str(README), "exec"), {"__name__": "readme_example"})
    assert out.getvalue().strip() == (f"contact episodes in a minute: paper {paper}, "
                                      f"straight ahead {straight}")
