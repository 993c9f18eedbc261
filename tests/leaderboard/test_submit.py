"""graspbench submit: the sandbox ends faulty submissions cleanly, records are signed, tampering is caught."""

from __future__ import annotations

import copy
import hashlib
import json
import re
import shutil
import textwrap
from pathlib import Path

import pytest

from graspbench.errors import SubmissionError
from graspbench.harness.results import load, save
from graspbench.harness.tasks import Task
from leaderboard.audit import verify_leaderboard
from leaderboard.sandbox import isolation
from leaderboard.signing import sign
from leaderboard.submit import submit
from tests.conftest import tree_digest
from tests.graspbench.hub.loopback_server import LoopbackServer

ROOT = Path(__file__).resolve().parents[2]
TINY = Task(
    "tiny-submission",
    1,
    "synthetic",
    protocol={"kind": "rdcv", "repeats": 2, "outer": 3, "inner": 2},
    seed=0,
    description="two repeats of 3 x 2 folds on the synthetic test dataset",
)
ISOLATED = isolation()["network"].startswith("none")


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("splits")


def _faulty(tmp_path: Path, kind: str, body: str) -> str:
    """A submission that behaves like the example except, on the benchmark's data (not on
    check_predictor's small dataset), in its fit."""
    path = tmp_path / f"faulty_{kind}.py"
    shutil.copy(ROOT / "examples" / "total_pressure.py", tmp_path / "total_pressure.py")  # in its own folder
    path.write_text(
        textwrap.dedent("""
        import sys, pathlib
        sys.path.insert(0, str(pathlib.Path(__file__).parent))
        from total_pressure import TotalPressure
        from graspbench import PredictorCard

        class Faulty(TotalPressure):
            card = PredictorCard(name="faulty-KIND", version="1.0", modalities=("tactile", "joints"),
                                 authors=("a tester",), license="MIT")

            def fit(self, X, y):
                if "graspbench-check" not in str(X.root):
        """).replace("KIND", kind)
        + textwrap.indent(textwrap.dedent(body), " " * 12)
        + "        return super().fit(X, y)\n"
    )
    return f"{path}:Faulty"


# The limits (wall clock, memory, processes) are held by the cheat corpus, which submits through the
# same path: tests/leaderboard/test_cheats.py::test_a_cheat_past_a_limit_is_stopped_and_named.
FAULTS = {
    "raise": ('raise RuntimeError("the submission broke")\n', "folds failed .*RuntimeError: the submission broke", {}),
}


@pytest.mark.parametrize("kind", sorted(FAULTS))
def test_a_faulty_submission_ends_cleanly_and_changes_nothing(kind, synthetic_root, store, tmp_path):
    body, message, limits = FAULTS[kind]
    board = tmp_path / "board"
    board.mkdir()
    before, data_before = tree_digest(board), tree_digest(synthetic_root)
    with pytest.raises(SubmissionError, match=message):
        submit(
            _faulty(tmp_path, kind, body), [TINY], data=synthetic_root, leaderboard=board, split_store=store, **limits
        )
    assert tree_digest(board) == before and tree_digest(synthetic_root) == data_before


@pytest.mark.skipif(not ISOLATED, reason=f"no network namespace here: {isolation()['network']}")
def test_a_submission_cannot_reach_the_network(synthetic_root, store, tmp_path):
    with LoopbackServer() as server:
        body = f'import urllib.request; urllib.request.urlopen("{server.url}/leak", timeout=5)\n'
        with pytest.raises(SubmissionError, match="folds failed .*(unreachable|refused)"):
            submit(
                _faulty(tmp_path, "network", body),
                [TINY],
                data=synthetic_root,
                leaderboard=tmp_path / "board",
                split_store=store,
            )
    assert server.log == []


@pytest.mark.skipif(not ISOLATED, reason=f"no read-only mounts here: {isolation()['filesystem']}")
def test_a_submission_cannot_write_to_the_data_or_the_leaderboard(synthetic_root, store, tmp_path):
    board = tmp_path / "board"
    board.mkdir()
    before, data_before, splits_before = tree_digest(board), tree_digest(synthetic_root), tree_digest(store)
    targets = [str(t) for t in (synthetic_root / "meta" / "info.json", board / "records.json", store / "x.npz")]
    body = f"""
    refused = []
    for target in {targets!r}:
        try:
            open(target, "w").write("overwritten")
        except OSError as exc:
            refused.append(exc.strerror)
        else:
            refused.append("WROTE " + target)
    raise RuntimeError("; ".join(refused))
    """
    with pytest.raises(SubmissionError, match="folds failed .*RuntimeError: ") as info:
        submit(_faulty(tmp_path, "write", body), [TINY], data=synthetic_root, leaderboard=board, split_store=store)
    reasons = str(info.value).split("RuntimeError: ", 1)[1].split(" (faulty_write.py")[0].split("; ")
    assert len(reasons) == 3 and set(reasons) <= {"Read-only file system", "No such file or directory"}, reasons
    assert tree_digest(board) == before and tree_digest(synthetic_root) == data_before
    after = tree_digest(store)  # the parent may have stored this task's splits; nothing else changed or appeared
    assert {k: after[k] for k in splits_before} == splits_before and not (store / "x.npz").exists()


@pytest.fixture(scope="module")
def board(synthetic_root, store, tmp_path_factory):
    board = tmp_path_factory.mktemp("board")
    (path,) = submit(
        f"{ROOT / 'examples' / 'total_pressure.py'}:TotalPressure",
        [TINY],
        data=synthetic_root,
        leaderboard=board,
        split_store=store,
    )
    return board, path


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_a_submission_is_filed_signed_and_verifies(board, synthetic_root):
    folder, path = board
    assert path == folder / "records" / "tiny-submission-v1" / "example-total-pressure-1.0.json"
    record = load(path)
    example = ROOT / "examples" / "total_pressure.py"
    assert record["submission"]["code"] == {str(example): hashlib.sha256(example.read_bytes()).hexdigest()}
    assert record["submission"]["isolation"] == isolation()
    assert (folder / "tasks" / "tiny-submission-v1.json").is_file()  # a task that is not shipped travels along
    assert verify_leaderboard(folder, data=str(synthetic_root)) == []


def _tampered(board, tmp_path, edit) -> list[str]:
    folder, path = board
    copy_ = tmp_path / "copy"
    shutil.copytree(folder, copy_)
    target = copy_ / path.relative_to(folder)
    record = load(target)
    edit(record)
    save(record, target)
    return verify_leaderboard(copy_)


def test_a_changed_score_is_caught(board, tmp_path):
    def edit(r):
        r["summary"][""]["accuracy"]["mean"] += 0.05

    problems = _tampered(board, tmp_path, edit)
    assert any("summary changed since the record was signed" in p for p in problems)
    assert any("summary does not follow from the stored predictions" in p for p in problems)


def test_a_changed_prediction_is_caught(board, tmp_path):
    def edit(r):
        r["units"][3]["p"][0] = 1.0 - r["units"][3]["p"][0]

    problems = _tampered(board, tmp_path, edit)
    assert re.search(r"units\[3\] changed since the record was signed \(repeat \d, fold \d", problems[0])
    assert [p for p in problems[1:] if "summary" not in p] == []  # the stored scores no longer follow either


def test_a_record_of_another_task_version_is_caught(board, tmp_path):
    def edit(r):
        r["task"]["protocol"]["outer"] = 5
        r["verification"] = sign(r)["verification"]  # digests re-forged: the task definition still disagrees

    problems = _tampered(board, tmp_path, edit)
    assert any(
        "task graspbench/tiny-submission-v1 differs from its current definition in protocol" in p for p in problems
    )


def test_a_record_of_another_dataset_is_caught(board, tmp_path):
    from graspbench.data.synthetic import write_synthetic_dataset

    other = write_synthetic_dataset(tmp_path / "other", n_episodes=12, seed=99).root
    problems = verify_leaderboard(board[0], data=str(other))
    assert problems and "dataset fingerprint" in problems[0]


def test_rerunning_a_submission_reproduces_its_scores(board, synthetic_root):
    assert verify_leaderboard(board[0], data=str(synthetic_root), rerun=True) == []


def test_a_newcomer_writes_a_predictor_from_the_readme_and_it_is_ranked(board, synthetic_root, store, tmp_path):
    from leaderboard.site import build_site, records_in

    filed, filed_path = board

    readme = (ROOT / "docs" / "predictors.md").read_text()
    code = readme.split("<!-- submitter-guide-example -->", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    (tmp_path / "my_predictor.py").write_text(code)
    board = tmp_path / "board"
    submit(
        f"{tmp_path / 'my_predictor.py'}:MeanPressure",
        [TINY],
        data=synthetic_root,
        leaderboard=board,
        split_store=store,
    )
    # the entry it is ranked against: the example's record, filed through the same sandbox by the fixture
    shutil.copy(filed_path, board / filed_path.relative_to(filed))
    index = build_site(records_in(board / "records"), tmp_path / "site").read_text()
    assert "my-mean-pressure 0.1" in index and "example-total-pressure" in index
    rows = re.findall(r"<tr class='[a-z]*'><td class=name data-sort='([^']+)'>", index)
    assert sorted(rows) == ["example-total-pressure 1.0", "my-mean-pressure 0.1"]
    assert json.loads((board / "tasks" / "tiny-submission-v1.json").read_text())["name"] == "tiny-submission"


def test_a_submission_without_authors_or_licence_is_refused(synthetic_root, store, tmp_path):
    path = tmp_path / "anonymous.py"
    path.write_text(
        (ROOT / "examples" / "total_pressure.py")
        .read_text()
        .replace('authors=("graspbench developers",),', "")
        .replace('license="Apache-2.0",', "")
    )
    with pytest.raises(SubmissionError, match="incomplete card: card.authors is empty; card.license is empty"):
        submit(f"{path}:TotalPressure", [TINY], data=synthetic_root, leaderboard=tmp_path / "board", split_store=store)
    assert not (tmp_path / "board" / "records").exists()


def test_the_site_does_not_compare_records_drawn_on_other_splits(board, tmp_path):
    from leaderboard.site import build_site

    record = load(board[1])
    other = copy.deepcopy(record)
    other["predictor"]["card"]["name"] = "on-another-dataset"
    other["splits"]["digest"] = "0" * 16
    other["summary"][""]["accuracy"]["mean"] = -1.0  # ranked below the original
    index = build_site([record, other], tmp_path / "site").read_text()
    assert "other splits: not compared" in index and "example-total-pressure 1.0" in index


def test_a_changed_signature_is_caught(board, tmp_path):
    def edit(r):
        value = r["verification"]["signature"]["value"]
        r["verification"]["signature"]["value"] = ("A" if value[0] != "A" else "B") + value[1:]

    assert any("signature: does not match the record's digest" in p for p in _tampered(board, tmp_path, edit))


def test_a_record_re_signed_by_an_untrusted_key_is_caught(board, tmp_path):
    from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

    def edit(r):
        r["units"][0]["p"] = [1.0 - p for p in r["units"][0]["p"]]
        body = {k: v for k, v in r.items() if k != "verification"}
        from graspbench.harness.results import rescore

        r.clear()
        r.update(sign(rescore(body), Ed25519PrivateKey.generate()))  # a forger's own key, every digest right

    problems = _tampered(board, tmp_path, edit)
    assert len(problems) == 1 and "which this leaderboard does not trust" in problems[0]


def test_a_changed_metric_version_is_caught_and_a_later_metric_breaks_no_record(board, tmp_path):
    def edit(r):
        r["metrics"]["version"] = 1

    assert any("metrics changed since the record was signed" in p for p in _tampered(board, tmp_path, edit))
    folder, path = board
    record = load(path)
    assert record["metrics"]["version"] == 2 and "brier" in record["metrics"]["names"]
    # A record scored before a metric existed: its summary lacks it, and it verifies all the same.
    from graspbench.harness.metrics import METRICS
    from graspbench.harness.results import rescore

    older = {k: v for k, v in record.items() if k != "verification"}
    older["metrics"] = {"version": 2, "names": [m for m in METRICS if m != "brier"]}
    older = rescore(older)
    assert "brier" not in older["summary"][""]
    from leaderboard.signing import signing_key, verify_record

    key, _ = signing_key()
    assert verify_record(sign(older, key)) == []
    assert "brier" in rescore(older, upgrade=True)["summary"][""]


def test_a_rescore_differing_in_the_last_bits_verifies_and_one_differing_in_a_score_does_not(board):
    """Another numpy or scikit-learn may compute a log loss 1-2 float64 steps off (the 3.12 environment
    does on 3 shipped records): that verifies; a score off by 1e-9 of itself does not."""
    import math

    from leaderboard.signing import RESCORE_RTOL, signing_key, verify_record

    _, path = board
    key, _ = signing_key()
    record = {k: v for k, v in load(path).items() if k != "verification"}
    stats = record["summary"][""]["log_loss"]
    mean = stats["mean"]
    stats["mean"] = math.nextafter(math.nextafter(mean, math.inf), math.inf)  # two steps up
    assert verify_record(sign(record, key)) == []
    stats["mean"] = mean * (1 + 1000 * RESCORE_RTOL)
    assert verify_record(sign(record, key)) == [
        "summary does not follow from the stored predictions (with the record's metric version)"
    ]


# --- which copy a record was scored on (issue 40: records on a user's own recording) --------------
def _as_reference(monkeypatch, tmp_path, dataset_id: str, root: Path) -> None:
    """Make ``root`` the reference copy of ``dataset_id`` (a references.json of the test's own)."""
    from graspbench.data.fingerprint import content_digest, fingerprint
    from graspbench.hub import download

    refs = tmp_path / "references.json"
    refs.write_text(json.dumps({dataset_id: {"fingerprint": fingerprint(root), "content": content_digest(root)}}))
    monkeypatch.setattr(download, "REFERENCES", refs)


def test_a_record_names_its_copy_and_says_it_is_not_reference_data(board, synthetic_root, monkeypatch, tmp_path):
    from graspbench.data.fingerprint import content_digest, fingerprint
    from graspbench.harness.results import data_generation

    folder, path = board
    data = load(path)["dataset"]
    assert "path" not in data  # a local path names nothing on another machine
    assert data["name"] == "synthetic" and data["fingerprint"] == fingerprint(synthetic_root)
    assert data["content"] == content_digest(synthetic_root) and data["reference"] is None
    problems, checked = verify_leaderboard(folder, report=True)
    assert problems == [] and len(checked["other data"]) == 1  # labelled on a board of one's own, not a problem
    assert "not the reference data of synthetic" in checked["other data"][0]
    _as_reference(monkeypatch, tmp_path, "synthetic", synthetic_root)
    assert data_generation(load(path)) == 0  # the same copy, once it is the reference: derived, not claimed
    problems, checked = verify_leaderboard(folder, report=True)
    assert checked["other data"] == [] and len(problems) == 1
    assert "says it was scored on not the reference data of synthetic, but references.json now makes" in problems[0]


def test_the_shipped_board_refuses_another_copy_before_any_work(synthetic_root, store, monkeypatch, tmp_path):
    import leaderboard
    from leaderboard.submit import refuse_other_data

    shipped = tmp_path / "shipped"
    shipped.mkdir()
    monkeypatch.setattr(leaderboard, "SHIPPED_BOARD", shipped.resolve())
    spec = f"{ROOT / 'examples' / 'total_pressure.py'}:TotalPressure"
    with pytest.raises(
        SubmissionError, match=r"is not the reference data of synthetic .*is the shipped leader.*nothing was run"
    ):
        submit(spec, [TINY], data=synthetic_root, leaderboard=shipped, split_store=store)
    assert list(shipped.iterdir()) == []
    refuse_other_data(spec, [TINY], synthetic_root, tmp_path / "mine")  # any other folder takes it
    _as_reference(monkeypatch, tmp_path, "synthetic", synthetic_root)
    refuse_other_data(spec, [TINY], synthetic_root, shipped)  # the reference copy: the shipped board takes it


def test_the_shipped_board_reports_a_record_on_other_data_as_a_problem(board, monkeypatch, tmp_path):
    import leaderboard

    copy_ = tmp_path / "copy"
    shutil.copytree(board[0], copy_)
    monkeypatch.setattr(leaderboard, "SHIPPED_BOARD", copy_.resolve())
    problems, checked = verify_leaderboard(copy_, report=True)
    assert checked["other data"] == []
    assert len(problems) == 1 and "the shipped leaderboard files reference data only" in problems[0]


@pytest.mark.parametrize("field, value", [("content", "0" * 16), ("reference", 0), ("name", "sim-hierarchy-v3")])
def test_a_changed_copy_identity_is_caught(board, tmp_path, field, value):
    def edit(r):
        r["dataset"][field] = value

    assert any("dataset.identity changed since the record was signed" in p for p in _tampered(board, tmp_path, edit))


def test_a_record_of_another_copy_is_shown_but_never_ranked_among_reference_entries(
    board, synthetic_root, monkeypatch, tmp_path
):
    from leaderboard.site import build_site

    _as_reference(monkeypatch, tmp_path, "synthetic", synthetic_root)
    record = load(board[1])
    mine = copy.deepcopy(record)
    mine["predictor"]["card"]["name"] = "on-my-own-recording"
    mine["dataset"].update(fingerprint="1" * 16, content="2" * 16, reference=None)
    mine["summary"][""]["accuracy"]["mean"] = 2.0  # above the reference entry: still never its best
    index = build_site([record, mine], tmp_path / "site", figures=False).read_text()
    cells = {
        name: row
        for name, row in re.findall(r"<tr class='[a-z]*'><td class=name data-sort='([^']+)'>(.*?)</tr>", index)
    }
    assert "class='best'" in cells["example-total-pressure 1.0"]
    assert "class='best'" not in cells["on-my-own-recording 1.0"]
    assert "not the reference data of synthetic: not ranked" in cells["on-my-own-recording 1.0"]


def test_the_page_shows_intervals_within_the_metric_and_says_when_there_is_none(board, tmp_path):
    from leaderboard.site import _interval, build_site

    assert _interval({"low": -0.117, "high": 0.417}, "tpr_at_fpr05") == "[0.000, 0.417]"
    assert _interval({"low": 0.81, "high": 1.04}, "balanced_accuracy") == "[0.810, 1.000]"
    assert _interval({"low": -1.47, "high": 7.09}, "log_loss") == "[0.000, 7.090]"  # no upper end
    assert _interval({"low": float("nan"), "high": float("nan"), "n": 1}, "accuracy") == "no interval (a single score)"
    record = load(board[1])
    record["summary"][""]["accuracy"].update(low=float("nan"), high=float("nan"))
    index = build_site([record], tmp_path / "site", figures=False).read_text()
    assert "no interval (a single score)" in index and "[nan" not in index


def test_a_copy_is_a_reference_by_its_bytes_or_by_its_content(monkeypatch, tmp_path):
    from graspbench.hub import download
    from graspbench.hub.download import describe_generation, reference_generation

    chain = {"fingerprint": "f0", "content": "c0", "previous": {"fingerprint": "f1", "content": None}}
    chain["previous"]["previous"] = {"fingerprint": "f0", "content": None}  # a chain may name one copy twice
    refs = tmp_path / "references.json"
    refs.write_text(json.dumps({"d": chain}))
    monkeypatch.setattr(download, "REFERENCES", refs)
    assert reference_generation("d", "f0") == 0 and reference_generation("d", "f0", "other pyarrow's digest") == 0
    assert reference_generation("d", "re-encoded", "c0") == 0  # other bytes, the same content
    assert reference_generation("d", "f1", "c9") == 1 and reference_generation("d", "f9", "c9") is None
    assert reference_generation("unlisted", "f0", "c0") is None
    assert describe_generation("d", 1) == "an earlier reference copy of d (1 back: f1)"
    assert describe_generation("d", 7) == "a reference copy of d no longer listed (7 back)"  # a stale claim: no crash


def test_a_record_is_judged_by_its_signed_task_not_by_an_added_name(board, synthetic_root, monkeypatch, tmp_path):
    from graspbench.harness.results import data_generation

    _as_reference(monkeypatch, tmp_path, "sim-hierarchy-v3", synthetic_root)  # the copy is v3's, not synthetic's
    record = load(board[1])
    record["dataset"]["name"] = "sim-hierarchy-v3"
    assert data_generation(record) is None  # the task reads "synthetic": the name changes nothing

    def edit(r):
        del r["dataset"]["content"]  # as a record filed before records named their copy (no signed identity)
        r["dataset"]["name"] = "sim-hierarchy-v3"

    problems = _tampered(board, tmp_path, edit)
    assert any("dataset.name sim-hierarchy-v3 is not the task's dataset synthetic" in p for p in problems)


def test_a_folder_inside_the_shipped_board_is_the_shipped_board(synthetic_root, monkeypatch, tmp_path):
    import leaderboard
    from leaderboard.submit import refuse_other_data

    monkeypatch.setattr(leaderboard, "SHIPPED_BOARD", tmp_path.resolve())
    with pytest.raises(SubmissionError, match="is the shipped leaderboard"):
        refuse_other_data("x.py:X", [TINY], synthetic_root, tmp_path / "records")


def test_best_is_among_entries_on_the_most_repeats_and_rows_go_by_score(board, tmp_path):
    from leaderboard.site import build_site

    record = load(board[1])
    fewer = copy.deepcopy(record)
    fewer["predictor"]["card"]["name"] = "on-one-repeat"
    fewer["splits"]["repeats"] = 1  # as a budget of 1 of the task's 2 repeats files it
    fewer["summary"][""]["accuracy"]["mean"] = 2.0
    worse = copy.deepcopy(record)
    worse["predictor"]["card"]["name"] = "worse"
    worse["summary"][""]["accuracy"]["mean"] = -1.0
    index = build_site([worse, record, fewer], tmp_path / "site", figures=False).read_text()
    rows = re.findall(r"<tr class='[a-z]*'><td class=name data-sort='([^']+)'>(.*?)</tr>", index)
    assert [name for name, _ in rows] == ["on-one-repeat 1.0", "example-total-pressure 1.0", "worse 1.0"]
    best = [name for name, row in rows if "class='best'" in row]
    assert best == ["example-total-pressure 1.0"]  # the highest mean is on 1 repeat of 2: not the best


def test_rescoring_re_signs_only_records_that_verify_as_filed(board, tmp_path):
    from leaderboard.audit import rescore_leaderboard

    intact = tmp_path / "intact"
    shutil.copytree(board[0], intact)
    (line,) = rescore_leaderboard(intact)
    assert "signed with" in line and verify_leaderboard(intact) == []
    edited = tmp_path / "edited"
    shutil.copytree(board[0], edited)
    target = edited / board[1].relative_to(board[0])
    record = load(target)
    record["units"][0]["p"][0] = 1.0 - record["units"][0]["p"][0]  # a prediction changed after signing
    save(record, target)
    before = tree_digest(edited)
    with pytest.raises(SubmissionError, match=r"units\[0\] changed since the record was signed .*; not re-signed"):
        rescore_leaderboard(edited)
    assert tree_digest(edited) == before  # the edit was not made valid, nothing was written


def test_the_page_command_leaves_out_a_record_edited_after_signing(board, tmp_path, capsys):
    from graspbench.cli.main import main

    copy_ = tmp_path / "copy"
    shutil.copytree(board[0], copy_)
    assert main(["leaderboard", "build", "--leaderboard", str(copy_), "--out", str(tmp_path / "site")]) == 0
    assert "example-total-pressure 1.0" in (tmp_path / "site" / "index.html").read_text()
    target = copy_ / board[1].relative_to(board[0])
    record = load(target)
    record["summary"][""]["accuracy"]["mean"] = 0.99  # a better score, typed in
    save(record, target)
    capsys.readouterr()
    assert main(["leaderboard", "build", "--leaderboard", str(copy_), "--out", str(tmp_path / "site")]) == 0
    assert "left out: " in capsys.readouterr().err
    assert "example-total-pressure 1.0" not in (tmp_path / "site" / "index.html").read_text()
