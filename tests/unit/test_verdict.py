"""The one validity type: its summary form, its reading back, its summary line."""

from eild_lmp.loadings import TESTS, loading_test
from eild_lmp.loadings.validity import Validity


def test_a_verdict_round_trips_through_the_summary_form():
    v = Validity({"end_break_fraction": 0.55, "other": None}, ("the ends crushed",), {"n_breaks_pre_peak": 40},
                 {"max_share": 0.4})
    d = v.to_dict()
    assert list(d) == ["end_break_fraction", "other", "valid", "reasons", "n_breaks_pre_peak", "criteria"]
    assert d["valid"] is False and Validity.from_dict(d) == v
    assert Validity.of({"validity": d}) == v and Validity.of({"validity": None}) is None and Validity.of(None) is None


def test_a_run_without_a_verdict_or_with_a_bare_false_is_not_valid():
    assert not Validity.holds({"status": "completed"})
    bare = Validity.of({"validity": {"valid": False}})
    assert not bare.valid and "no reason" in bare.reasons[0]
    assert Validity.holds({"validity": Validity({"x": 0.9}).to_dict()})


def test_an_added_check_keeps_the_first_verdict_and_adds_its_own():
    ends = Validity({"end_break_fraction": 0.1}, (), {"n_breaks_pre_peak": 10}, {"max_share": 0.4})
    passed = ends.with_check("confinement_break_fraction", 0.05, None, {"max_confinement_share": 0.1})
    assert passed.valid and list(passed.shares) == ["end_break_fraction", "confinement_break_fraction"]
    failed = ends.with_check("confinement_break_fraction", 0.5, "the confinement damaged it", {})
    assert not failed.valid and failed.reasons == ("the confinement damaged it",) and ends.valid


def test_the_summary_line_shows_each_labelled_share_and_every_reason():
    v = Validity({"a": 0.954, "b": None}, ("b could not be measured",))
    lines = v.lines((("a", "breaks at A"), ("b", "breaks at B")))
    assert lines[0] == "  validity      INVALID: breaks at A 95%, breaks at B n/a"
    assert lines[1].strip() == "- b could not be measured" and len(lines) == 2
    assert v.describe() == "invalid: b could not be measured"


def test_every_test_labels_shares_its_summary_line_shows():
    for name in TESTS:
        labels = loading_test(name).validity_labels
        assert labels and all(key and text for key, text in labels), name
        line = loading_test(name).validity_lines({"validity": Validity({k: 0.5 for k, _ in labels}).to_dict()})[0]
        assert line.count("50%") == len(labels), name
