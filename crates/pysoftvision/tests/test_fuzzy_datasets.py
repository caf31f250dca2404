"""pysoftvision.FuzzyEngine on fuzzylite's own reference datasets (the ``.fld`` file beside each
FLL example pyfuzzylite 8 ships: inputs and fuzzylite's outputs, row by row, state carried), with
``evaluate_many(..., sequential=True)``; and the engine pickles and copies.

The Rust suite (crates/fuzzy/tests/fuzzylite_conformance.rs) checks the same data; this checks it
through the Python binding and against pyfuzzylite itself on the one dataset pyfuzzylite misses.
"""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

import numpy as np
import pytest

fl = pytest.importorskip("fuzzylite", minversion="8.0")

import pysoftvision  # noqa: E402

EXAMPLES = Path(fl.__file__).parent / "examples"
DATASETS = sorted(EXAMPLES.rglob("*.fld"))
# pyfuzzylite 8.0.6 misses this one by 7.6e-5 itself; we must agree with pyfuzzylite there
REFERENCE_DISAGREES = {"terms/discrete"}


def name(path: Path) -> str:
    return str(path.relative_to(EXAMPLES).with_suffix(""))


def load(path: Path) -> tuple[pysoftvision.FuzzyEngine, np.ndarray, np.ndarray]:
    engine = pysoftvision.FuzzyEngine.from_fll(path.with_suffix(".fll").read_text(), strict=False)
    data = np.loadtxt(path, skiprows=1, ndmin=2)
    ni = len(engine.input_names)
    return engine, data[:, :ni], data[:, ni:]


def close(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    both_nan = np.isnan(got) & np.isnan(want)
    return both_nan | (got == want) | (np.abs(got - want) <= 1e-6 * np.maximum(1.0, np.abs(want)))


def test_sixty_one_datasets_are_shipped() -> None:
    assert len(DATASETS) == 61


@pytest.mark.parametrize("path", DATASETS, ids=[name(p) for p in DATASETS])
def test_dataset_agrees_row_by_row(path: Path) -> None:
    engine, x, want = load(path)
    got = engine.evaluate_many(x, sequential=True)
    ok = close(got, want)
    if name(path) in REFERENCE_DISAGREES:
        ref = fl.FllImporter().from_file(str(path.with_suffix(".fll")))
        expected = []
        for row in x:
            for v, value in zip(ref.input_variables, row):
                v.value = value
            ref.process()
            expected.append([float(np.ravel(o.value)[0]) for o in ref.output_variables])
        assert close(got, np.array(expected)).all()
        return
    bad = np.argwhere(~ok)
    assert ok.all(), f"{len(bad)} values disagree, first rows {bad[:3].tolist()}"


def test_sequential_carries_state_and_batch_does_not() -> None:
    text = (EXAMPLES / "mamdani" / "simple_dimmer.fll").read_text()
    # lock-previous with no rule firing below 0.25 (Ambient's DARK starts there)
    text = text.replace("lock-previous: false", "lock-previous: true").replace(
        "term: DARK Triangle 0.000 0.250 0.500", "term: DARK Triangle 0.250 0.375 0.500"
    )
    e = pysoftvision.FuzzyEngine.from_fll(text)
    x = np.array([[0.4], [0.1], [0.1]])
    seq = e.evaluate_many(x, sequential=True)
    ind = e.evaluate_many(x)
    assert np.isfinite(seq).all() and seq[1, 0] == seq[0, 0] == seq[2, 0]
    assert np.isnan(ind[1:]).all()


def test_pickle_and_copies_evaluate_the_same() -> None:
    e = pysoftvision.FuzzyEngine.from_fll(
        (EXAMPLES / "takagi_sugeno" / "matlab" / "juggler.fll").read_text(), strict=False
    )
    x = np.random.default_rng(0).uniform(-2, 2, size=(200, len(e.input_names)))
    want = e.evaluate_many(x)
    for other in (pickle.loads(pickle.dumps(e)), copy.copy(e), copy.deepcopy(e)):
        assert isinstance(other, pysoftvision.FuzzyEngine)
        np.testing.assert_array_equal(other.evaluate_many(x), want)
        assert other.to_fll() == e.to_fll()


def test_empty_engine_text_is_an_error() -> None:
    for text in ["", "# only a comment\n"]:
        with pytest.raises(ValueError, match="no engine"):
            pysoftvision.FuzzyEngine.from_fll(text)
        with pytest.raises(ValueError, match="no engine"):
            pysoftvision.FuzzyEngine.from_fis(text)
