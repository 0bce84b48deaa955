"""summary.json: one writer, one strict reader, the bytes every run has written."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from attentional.errors import InputError
from attentional.summaries.ablations import AblationRow, AblationsSummary
from attentional.summaries.compare import CompareSummary, Estimate, RuleMeasures, Study
from attentional.summaries.fig3 import Fig3Row, Fig3Summary, SessionOutcomes, Switching
from attentional.summaries.files import SummaryModel, field_path, read_summary, write_summary
from attentional.summaries.forward_models import ForwardModelEntry, ForwardModelsSummary

DATA = Path(__file__).with_name("data")
"""The summary.json of a small run of each experiment (the pinned-bytes runs)."""

SHIPPED: dict[str, type[SummaryModel]] = {
    "fig3": Fig3Summary,
    "forward_models": ForwardModelsSummary,
    "ablations": AblationsSummary,
    "compare": CompareSummary,
}


def _fig3() -> Fig3Summary:
    row = Fig3Row(
        iterations=250000,
        ratio=0.8125,
        ci_low=0.5,
        ci_high=1.0,
        mean_of_ratios=0.75,
        mean_ratio_shortest=None,
        simulations_with_recharge=3,
        mean_deliveries=9.5,
        ratio_steps=0.75,
        ratio_steps_ci_low=0.5,
        ratio_steps_ci_high=None,
    )
    exact = row.model_copy(update={"iterations": "exact", "ratio": 1.0})
    switching = Switching(
        switching_success=2 / 3,
        simulations_without_switch=0,
        episodes=7,
        episodes_succeeded=1.0,
        episodes_full=None,
        episodes_uncounted=1,
        handovers_per_recharge=0.1,
    )
    outcomes = SessionOutcomes(
        success=2,
        truncated=1,
        depleted=0,
        mean_steps=812.5,
        mean_recharges=2.0,
        mean_switches_to_power=2.0,
        mean_bumps_sobj=0.0,
        mean_touches_minus=None,
        steps_per_delivery=85.5,
        mean_dodging_steps=120.0,
        mean_stays_with_move=0.5,
    )
    return Fig3Summary(
        simulations=3,
        layout="fig2",
        fig3=(row, exact),
        switching={"250000": switching, "exact": switching},
        collision_probability={"250000": 1 / 3, "exact": 0.0},
        collisions_per_1000_steps={"250000": 0.41, "exact": None},
        sessions={"250000": outcomes, "exact": outcomes},
    )


def _ablations() -> AblationsSummary:
    ran = AblationRow(
        variant="default",
        level="exact",
        ratio=1.0,
        ratio_ci_low=0.9,
        ratio_ci_high=1.1,
        n=2,
        deliveries=10.0,
        depleted=0.0,
        switching_success=1.0,
        handovers_per_recharge=None,
        collisions_per_1000_steps=0.5,
        bumps_sobj=0.0,
        touches_minus=1.5,
        steps=900.0,
        ratio_steps=1.0,
        ratio_steps_ci_low=0.85,
        ratio_steps_ci_high=1.2,
        steps_per_delivery=90.0,
        dodging_steps=210.5,
        stays_with_move=0.0,
    )
    numbers = dict.fromkeys(
        ("ratio", "ratio_ci_low", "ratio_ci_high", "deliveries", "depleted", "steps", "ratio_steps")
    )
    skipped = ran.model_copy(
        update={**numbers, "variant": "without Collision-Avoidance", "n": 0, "not_run": "why"}
    )
    return AblationsSummary(simulations=2, ablations=(ran, skipped))


def _compare() -> CompareSummary:
    estimate = Estimate(value=0.5, low=0.25, high=None)
    measures = RuleMeasures(
        simulations=2,
        with_recharge_cycle=1,
        full_sessions=estimate,
        deliveries=Estimate(value=9.0, low=8.0, high=10.0),
        depleted=estimate,
        collisions_per_1000_steps=estimate,
        bumps_sobj=estimate,
        touches_minus=estimate,
        mean_recharge_cycle_length=Estimate(value=None, low=None, high=None),
        steps=estimate,
        mean_recharge_cycle_steps=Estimate(value=None, low=None, high=None),
        steps_per_delivery=Estimate(value=95.0, low=90.0, high=None),
        dodging_steps=estimate,
        stays_with_move=Estimate(value=0.0, low=0.0, high=0.0),
    )
    study = Study(
        title="default simulations",
        simulations=2,
        levels=("1000", "exact"),
        rules={"attention": {"1000": measures, "exact": measures}},
        skipped_rules={"joint": "why"},
    )
    return CompareSummary(
        layout="fig2", rules=("attention", "joint"), studies={"default": study}, skipped={}
    )


def _forward_models() -> ForwardModelsSummary:
    entry = ForwardModelEntry(
        experience=50,
        one_step_error=0.25,
        error_ci=(None, 0.5),
        predictions=12,
        collisions_per_1000_steps=2.5,
        collisions_ci=(0.0, 5.0),
        collision_probability=0.5,
        mean_deliveries=3.0,
        learned=40.5,
        in_range=41.0,
        learned_in_range=12.5,
    )
    return ForwardModelsSummary(
        simulations=2,
        layout="fig2",
        value_maps_level=400,
        worlds={"stationary": 0},
        forward_models={"stationary": {"attention": (entry, entry)}},
    )


BUILT = [_fig3, _forward_models, _ablations, _compare]


@pytest.mark.parametrize("build", BUILT, ids=lambda build: build.__name__[1:])
def test_a_summary_read_back_is_the_summary_written(build, tmp_path: Path) -> None:
    summary = build()
    write_summary(tmp_path / "summary.json", summary)
    assert read_summary(tmp_path / "summary.json", type(summary)) == summary


def test_the_file_is_indented_json_with_sorted_keys_none_as_null(tmp_path: Path) -> None:
    summary = _fig3()
    write_summary(tmp_path / "summary.json", summary)
    text = (tmp_path / "summary.json").read_text("utf-8")
    document = summary.model_dump()
    assert text == json.dumps(document, indent=2, sort_keys=True) + "\n"
    assert '"mean_ratio_shortest": null' in text
    assert '"iterations": 250000' in text and '"iterations": "exact"' in text
    assert '"switching_success": 0.6666666666666666' in text  # floats as Python writes them


def test_a_row_that_ran_has_no_not_run_key_and_one_skipped_has_its_reason(tmp_path: Path) -> None:
    write_summary(tmp_path / "summary.json", _ablations())
    ran, skipped = json.loads((tmp_path / "summary.json").read_text("utf-8"))["ablations"]
    assert "not_run" not in ran and skipped["not_run"] == "why"
    table = read_summary(tmp_path / "summary.json", AblationsSummary).ablations
    assert [row.is_run for row in table] == [True, False]


def test_a_nan_ratio_is_written_and_read_back_as_nan(tmp_path: Path) -> None:
    summary = _forward_models()
    entries = summary.forward_models["stationary"]["attention"]
    nan = entries[0].model_copy(update={"one_step_error": math.nan})
    summary = summary.model_copy(update={"forward_models": {"stationary": {"attention": (nan,)}}})
    write_summary(tmp_path / "summary.json", summary)
    assert '"one_step_error": NaN' in (tmp_path / "summary.json").read_text("utf-8")
    read = read_summary(tmp_path / "summary.json", ForwardModelsSummary)
    assert math.isnan(read.forward_models["stationary"]["attention"][0].one_step_error)


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_the_summary_of_a_small_run_parses_and_is_written_back_byte_for_byte(
    name: str, tmp_path: Path
) -> None:
    shipped = DATA / f"{name}.json"
    summary = read_summary(shipped, SHIPPED[name])
    write_summary(tmp_path / "summary.json", summary)
    assert (tmp_path / "summary.json").read_bytes() == shipped.read_bytes()


def test_the_small_runs_hold_what_their_tables_show() -> None:
    fig3 = read_summary(DATA / "fig3.json", Fig3Summary)
    assert [row.iterations for row in fig3.fig3] == [100, 200, 300, 400, "exact"]
    assert fig3.collisions_per_1000_steps["100"] == 5.0
    assert fig3.sessions["exact"].truncated == 1
    compare = read_summary(DATA / "compare.json", CompareSummary)
    assert compare.rules == ("attention", "top_q", "joint")
    assert compare.studies["default"].levels == ("400", "exact")
    exact = compare.studies["default"].rules["attention"]["exact"]
    assert exact.estimate("deliveries") == Estimate(value=6.0, low=6.0, high=6.0)
    with pytest.raises(KeyError):
        exact.estimate("simulations")


def _edited(tmp_path: Path, name: str, edit) -> Path:
    document = json.loads((DATA / f"{name}.json").read_text("utf-8"))
    edit(document)
    path = tmp_path / "summary.json"
    path.write_text(json.dumps(document, indent=2), encoding="utf-8")
    return path


def test_a_hand_edited_number_in_quotes_is_refused_in_one_line_naming_the_field(
    tmp_path: Path,
) -> None:
    path = _edited(tmp_path, "fig3", lambda d: d["fig3"][1].update(ratio="0.5"))
    with pytest.raises(InputError) as caught:
        read_summary(path, Fig3Summary)
    message = str(caught.value)
    assert message == (
        f"{path}: not a summary of fig3: fig3[1].ratio: input should be a valid number"
        " (found '0.5')"
    )
    assert "\n" not in message


@pytest.mark.parametrize(
    ("name", "edit", "field"),
    [
        ("ablations", lambda d: d["ablations"][0].update(n=True), "ablations[0].n"),
        ("ablations", lambda d: d["ablations"][2].update(extra=1), "ablations[2].extra"),
        ("compare", lambda d: d.pop("skipped"), "skipped: field required"),
        (
            "compare",
            lambda d: d["studies"]["default"]["rules"]["top_q"]["400"]["steps"].update(low="x"),
            "studies.default.rules.top_q.400.steps.low",
        ),
        ("forward_models", lambda d: d.update(worlds=[]), "worlds"),
    ],
)
def test_a_wrong_field_is_named_first(tmp_path: Path, name: str, edit, field: str) -> None:
    path = _edited(tmp_path, name, edit)
    with pytest.raises(InputError, match=f"^{path}: not a summary of .*: ") as caught:
        read_summary(path, SHIPPED[name])
    assert field in str(caught.value)


def test_a_file_that_is_not_json_or_not_there_is_refused_in_one_line(tmp_path: Path) -> None:
    path = tmp_path / "summary.json"
    path.write_text("{", encoding="utf-8")
    with pytest.raises(InputError, match=r"summary.json: not a summary of compare: invalid JSON"):
        read_summary(path, CompareSummary)
    with pytest.raises(InputError, match=r"missing.json: cannot read it"):
        read_summary(tmp_path / "missing.json", CompareSummary)
    path.write_text("[]", encoding="utf-8")
    with pytest.raises(InputError, match=r"not a summary of fig3: input should be an object$"):
        read_summary(path, Fig3Summary)


def test_a_field_path_names_list_places_in_brackets() -> None:
    assert field_path(("fig3", 0, "ratio")) == "fig3[0].ratio"
    assert field_path(("switching", "exact", "episodes")) == "switching.exact.episodes"
    assert field_path(()) == ""
