"""synvis reproduce: every section of the report, a self-contained HTML page, parts kept
on --resume, the same report twice (but for the wall times), bad input refused."""

import base64
import html.parser
import io
import json
import pathlib
import re

import pytest

from runs.cli import main
from runs.execution.stopping import Interrupted
from runs.reproduce import run as reproduce_run
from runs.reproduce.budgets import Budget
from runs.reproduce.parts import Context
from runs.reproduce.report_md import WALL_END, WALL_START

UNWRITABLE = "/proc/synvis-test"  # even root cannot make a folder here

#: A few seconds of every part that the quick budget runs.
TINY = Budget("tiny", openloop_repeats=1, openloop_speeds=(15.0,), angular_repeats=1,
              angles_deg=(-30, 0, 30), claims_repeats=1, table_minutes=0.05, table_seeds=1,
              table_speeds=(10.0,), explain_minutes=0.1, sensitivity_trajectories=None,
              confirm_minutes=None)

SECTIONS = ("summary", "provenance", "fig5", "fig6", "claims", "table2", "departure",
            "explain", "sensitivity", "confirm")


def _fixed_provenance():
    # other people commit to this tree while the tests run: the commit is not under test
    return {"synvis": "0.1.0", "git": {"commit": "0" * 40, "dirty": False}, "python": "3.11",
            "packages": {"numpy": "x"}, "kernels": {"mode": "portable"}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two identical tiny reproductions, in folders of their own."""
    patch = pytest.MonkeyPatch()
    patch.setattr("runs.reproduce.document.provenance", _fixed_provenance)
    try:
        folders = []
        for name in ("a", "b"):
            out = tmp_path_factory.mktemp(name)
            reproduce_run.reproduce(Context(out=out, budget=TINY, workers=1))
            folders.append(out)
        yield folders
    finally:
        patch.undo()


def _without_wall(text: str) -> str:
    head, _, rest = text.partition(WALL_START)
    _, _, tail = rest.partition(WALL_END)
    assert tail, "the wall times are not marked"
    return head + tail


class _Page(html.parser.HTMLParser):
    """Checks that every element is closed in order and collects the images and ids."""

    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__()
        self.stack, self.images, self.ids, self.fetched = [], [], set(), []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        for key in ("src", "href"):
            if key in attrs and not attrs[key].startswith("data:"):
                self.fetched.append(attrs[key])
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        if tag in ("link", "script", "iframe"):
            self.fetched.append(tag)
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, (tag, self.stack[-3:])
        self.stack.pop()


def _parsed(path) -> _Page:
    page = _Page()
    page.feed(path.read_text())
    page.close()
    assert not page.stack, page.stack
    return page


def test_every_section_is_in_both_reports(runs):
    out = runs[0]
    page = _parsed(out / "report.html")
    assert set(SECTIONS) <= page.ids
    md = (out / "report.md").read_text()
    for title in ("## Summary", "## Provenance", "## Figs. 4-5", "## Fig. 6",
                  "## The open-loop claims", "## Table II, the held-out test",
                  "## Table II: the held-out departure", "## Why the avoidances happen",
                  "## Sensitivity", "## Fit-table confirmation points"):
        assert title in md, title
    assert "Not run: the paper budget only (this is tiny)." in md
    for claim in ("Fig. 5: LGMD2 stays quiet in recession", "Fig. 6 (the angular sweep)",
                  "Table II: LGMDs & DSNs has the highest SR2", "+7.3 / +15.4"):
        assert claim in md, claim
    assert sorted(p.name for p in (out / "parts").iterdir()) == sorted(
        f"{name}.json" for name in ("openloop", "angular", "claims", "table_literal",
                                    "table_calibrated", "departure", "explain"))
    assert len(list((out / "trials").glob("*.json"))) == 14  # two tables and the departure


def test_every_table_says_its_budget(runs):
    lines = _without_wall((runs[0] / "report.md").read_text()).splitlines()
    headers = [k for k in range(1, len(lines)) if lines[k].startswith("|---")]
    assert len(headers) >= 8
    for k in headers:
        assert lines[k - 3].startswith("tiny budget: "), lines[k - 3]


def test_the_html_is_self_contained_and_every_figure_drawn(runs):
    import matplotlib.image

    out = runs[0]
    page = _parsed(out / "report.html")
    assert not page.fetched
    pngs = sorted((out / "figures").glob("*.png"))
    assert len(page.images) == len(pngs) == 9
    for src in page.images:
        prefix = "data:image/png;base64,"
        assert src.startswith(prefix)
        data = base64.b64decode(src[len(prefix):], validate=True)
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        pixels = matplotlib.image.imread(io.BytesIO(data), format="png")
        assert min(pixels.shape[:2]) > 100 and pixels.std() > 0.01  # not an empty canvas
    md = (out / "report.md").read_text()
    for png in pngs:
        assert f"(figures/{png.name})" in md


def test_the_same_run_gives_the_same_report_but_for_the_wall_times(runs):
    a, b = runs
    for name in ("report.md", "report.html"):
        text_a, text_b = (a / name).read_text(), (b / name).read_text()
        assert _without_wall(text_a) == _without_wall(text_b)
        assert text_a.count(WALL_START) == 1
    for png in (a / "figures").glob("*.png"):
        assert png.read_bytes() == (b / "figures" / png.name).read_bytes(), png.name


def _refusing(parts):
    def refuse(ctx):
        raise AssertionError("a finished part ran again")

    return tuple(reproduce_run.Part(p.name, p.title, refuse) for p in parts)


def test_resume_keeps_finished_parts_and_the_report(runs, monkeypatch, capsys):
    out = runs[0]
    before = (out / "report.md").read_text()
    monkeypatch.setattr(reproduce_run, "PARTS", _refusing(reproduce_run.PARTS))
    monkeypatch.setattr("runs.reproduce.document.provenance", _fixed_provenance)
    reproduce_run.reproduce(Context(out=out, budget=TINY, workers=1, resume=True))
    assert "finished earlier, kept" in capsys.readouterr().err
    after = (out / "report.md").read_text()
    assert _without_wall(after) == _without_wall(before)
    assert "kept from an earlier run" in after


def test_an_interrupted_run_keeps_the_parts_it_finished(tmp_path, monkeypatch):
    calls = []

    def finished(ctx):
        calls.append("first")
        return {"figures": {}}

    def stopped(ctx):
        raise Interrupted(2)

    parts = (reproduce_run.Part("openloop", "first", finished),
             reproduce_run.Part("angular", "second", stopped))
    monkeypatch.setattr(reproduce_run, "PARTS", parts)
    with pytest.raises(Interrupted) as stop:
        reproduce_run.reproduce(Context(out=tmp_path, budget=TINY, workers=1))
    assert "1 of 2 parts are kept" in stop.value.message and "--resume" in stop.value.message
    assert json.loads((tmp_path / "parts" / "openloop.json").read_text())["result"]
    assert not (tmp_path / "parts" / "angular.json").exists()
    monkeypatch.setattr(reproduce_run, "PARTS", (_refusing(parts[:1])[0], parts[1]))
    with pytest.raises(Interrupted):  # the first is kept: only the second runs again
        reproduce_run.reproduce(Context(out=tmp_path, budget=TINY, workers=1, resume=True))
    assert calls == ["first"]


@pytest.mark.parametrize("argv, needle", [
    (["--budget", "huge", "--out", "{tmp}/o"], "--budget: unknown budget 'huge'"),
    (["--out", UNWRITABLE], UNWRITABLE),
    (["--out", "{tmp}/o", "--study", "{tmp}/no-study"], "--study"),
    (["--out", "{tmp}/o", "--study", "{tmp}"], "chosen.json"),
    (["--out", "{tmp}/o", "--workers", "0"], "--workers"),
])
def test_bad_input_is_one_line_and_creates_nothing(tmp_path, capsys, argv, needle):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    before = sorted(tmp_path.rglob("*"))
    assert main(["reproduce", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("synvis: error: "), err
    assert needle.replace("{tmp}", str(tmp_path)) in err[0]
    assert sorted(tmp_path.rglob("*")) == before
    assert not pathlib.Path(UNWRITABLE).exists()


def test_confirmation_points_run_from_the_study_which_is_only_read(tmp_path, monkeypatch):
    import dataclasses

    from runs.fidelity import fit_table_space as space
    from runs.fidelity.profile import profile_path
    from runs.reproduce import document, parts_trials, report_md

    study = tmp_path / "study"
    (study / "profiles").mkdir(parents=True)
    (study / "profiles" / "knee_strict.toml").write_text(profile_path("literal").read_text())
    (study / "chosen.json").write_text(json.dumps({"points": [
        {"point": "knee_strict", "number": 3, "values": space.literal_values()}]}))
    before = sorted(study.rglob("*"))
    budget = dataclasses.replace(TINY, confirm_minutes=0.05, confirm_seeds=1)
    ctx = Context(out=tmp_path / "out", budget=budget, workers=1, study=str(study))
    result = json.loads(json.dumps(parts_trials.confirm_part(ctx)))
    assert sorted(study.rglob("*")) == before
    point = result["points"]["knee_strict"]
    assert set(point["pooled"]["strict"]) == {f"{m}@{r}" for m in ("lgmd2", "lgmd1+lgmd2",
                                                                    "lgmds+dsns") for r in (4, 7)}
    assert len(list((tmp_path / "out" / "trials").glob("*.json"))) == 12  # a full Table II
    blocks = document.build(ctx, {"confirm": result}, {}, [])
    text = report_md.render(blocks)
    assert "**knee_strict** (candidate #3: knee_strict)" in text
    assert re.search(r"open-loop: \d+ of 28 checks met", text)


def test_a_damaged_part_file_is_run_again_with_a_warning(tmp_path, monkeypatch, capsys):
    calls = []

    def part(ctx):
        calls.append(1)
        return {"figures": {}}

    monkeypatch.setattr(reproduce_run, "PARTS", (reproduce_run.Part("openloop", "first", part),))
    monkeypatch.setattr("runs.reproduce.document.build",  # the run, not the report, under test
                        lambda *args: [{"kind": "h1", "text": "report"}])
    ctx = Context(out=tmp_path, budget=TINY, workers=1, resume=True)
    reproduce_run.reproduce(ctx)
    (tmp_path / "parts" / "openloop.json").write_text("{")
    (tmp_path / "figures" / "fig5_literal.png").write_bytes(b"an older run's")
    capsys.readouterr()
    reproduce_run.reproduce(ctx)
    assert calls == [1, 1]
    assert "openloop.json: unreadable" in capsys.readouterr().err
    assert not (tmp_path / "figures" / "fig5_literal.png").exists()  # no part drew it
