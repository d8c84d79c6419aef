"""``tssopt reproduce``: the paper's claims side by side with closed forms and runs."""

import csv
import math

import pytest

from tssopt.cli import main
from tssopt.reproduce import CASES, reproduce_paper

ISSUE_CLAIMS = {
    # claim name (claims.csv) -> figure, from the issue's list
    "strain at beta0'=2": "2",
    "strain at beta0'=20": "2",
    "max |chi| at beta0'=2": "2",
    "max |phi| at beta0'=2": "2",
    "max |gamma| at beta0'=2": "2",
    "max |chi| at beta0'=20": "2",
    "max |phi| at beta0'=20": "2",
    "max |gamma| at beta0'=20": "2",
    "attitude period at beta0'=2": "2",
    "attitude period at beta0'=20": "2",
    "critical length at beta0'=2": "2",
    "critical length at beta0'=20": "2",
    "critical offset at beta0'=2": "2",
    "critical offset at beta0'=20": "2",
    "spin rate at end of deployment": "3",
    "spin rate eq. (10)": "3",
    "spin rate eq. (15)": "3",
    "initial strain fig3": "3",
    "final strain fig3": "3",
    "tether period after deployment": "3",
    "spin rate from tether period": "3",
    "steady-state |chi| fig3": "3",
    "steady-state |phi| fig3": "3",
    "steady-state |gamma| fig3": "3",
    "steady-state |eta| fig3": "3",
    "upper beta0' limit eq. (14)": "3",
    "lower beta0' limit eq. (14)": "3",
    "upper beta0' limit eq. (15)": "3",
    "lower beta0' limit eq. (15)": "3",
    "spin rate after retrieval fig4": "4",
    "initial strain fig4": "4",
    "final strain fig4": "4",
    "bounded |chi| fig5": "5",
    "steady-spin condition beta0'=280": "3",
    "steady-spin condition beta0'=150": "3",
}


def by_name(reproduction):
    return {claim.claim: claim for claim in reproduction.claims}


@pytest.fixture(scope="module")
def figure2():
    return by_name(reproduce_paper(["fig2"]))


def test_fig2_strains_and_periods_agree_with_the_closed_forms(figure2):
    for rate in (2, 20):
        strain = figure2[f"strain at beta0'={rate}"]
        assert strain.simulated == pytest.approx(strain.closed_form, rel=1e-3)  # eq. (4), 0.1 %
        period = figure2[f"attitude period at beta0'={rate}"]
        assert period.simulated == pytest.approx(period.closed_form, rel=5e-3)  # eq. (12), 0.5 %
        tether = figure2[f"tether period at beta0'={rate}"]
        assert tether.simulated == pytest.approx(tether.closed_form, rel=2e-2)
    # The paper's "0.005 orbits" is a digit slip: eq. (12) and the model both give 0.0501.
    assert figure2["attitude period at beta0'=20"].closed_form == pytest.approx(0.0501, abs=1e-4)
    assert "contradicts" in figure2["attitude period at beta0'=20"].note


def test_fig2_attitude_peaks_match_the_paper_but_yaw_at_spin_2(figure2):
    for name in ("chi", "phi"):
        claim = figure2[f"max |{name}| at beta0'=2"]
        assert abs(claim.rel_diff_paper) < 0.05
    for name in ("chi", "phi", "gamma"):
        assert abs(figure2[f"max |{name}| at beta0'=20"].rel_diff_paper) < 0.05
    gamma = figure2["max |gamma| at beta0'=2"]
    assert gamma.rel_diff_paper < -0.05 and gamma.note


def test_fig3_and_fig4_spin_rates_to_the_accuracy_the_assumptions_allow():
    claims = by_name(reproduce_paper(["fig3", "fig4"]))
    # Eq. (15) (stretch included): the turn-averaged spin after the deployment, within 1 %.
    stretched = claims["spin rate eq. (15)"]
    assert stretched.simulated == pytest.approx(stretched.closed_form, rel=1e-2)
    # Eq. (10) as printed: 1.65 is an arithmetic slip for 1.81.
    assert claims["spin rate eq. (10)"].closed_form == pytest.approx(1.81)
    # Eq. (9) once the simulated change of angular momentum is put in: within 2 %.
    averaged = claims["turn-averaged spin after retrieval fig4"]
    corrected = float(averaged.note.split("gives ")[1].split(" ")[0])
    assert averaged.simulated == pytest.approx(corrected, rel=2e-2)
    # β' after the deployment peaks at the paper's 2.735 (its tether period 0.207 orbit).
    assert claims["spin rate from tether period"].simulated == pytest.approx(2.735, rel=2e-3)
    assert claims["tether period after deployment"].simulated == pytest.approx(0.207, rel=2e-2)
    # Every difference above 5 % carries its reason.
    for claim in claims.values():
        if isinstance(claim.rel_diff_paper, float) and abs(claim.rel_diff_paper) > 0.05:
            assert claim.note, claim.claim


def test_unknown_part_is_refused():
    with pytest.raises(ValueError, match="unknown case"):
        reproduce_paper(["fig9"])
    assert "critical" in CASES


def read_claims(path):
    with path.open() as handle:
        return list(csv.DictReader(handle))


def test_cli_writes_the_report(tmp_path):
    assert main(["reproduce", "-o", str(tmp_path), "--only", "fig2", "-q"]) == 0
    rows = read_claims(tmp_path / "claims.csv")
    assert list(rows[0]) == [
        "claim",
        "figure",
        "quantity",
        "paper",
        "closed_form",
        "simulated",
        "rel_diff_paper",
        "note",
    ]
    assert all(all(row[column] != "" for column in row) for row in rows)
    for name in ("report.md", "report.html", "fig2.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert "<table>" in (tmp_path / "report.html").read_text()
    assert main(["reproduce", "-o", str(tmp_path), "--only", "fig2", "-q"]) == 2  # kept


@pytest.mark.slow
def test_full_reproduction_has_every_claim_with_its_reasons(tmp_path):
    assert main(["reproduce", "-o", str(tmp_path), "-q"]) == 0
    rows = {row["claim"]: row for row in read_claims(tmp_path / "claims.csv")}
    for name, figure in ISSUE_CLAIMS.items():
        assert name in rows, name
        assert rows[name]["figure"] == figure
    for row in rows.values():
        assert all(row[column] != "" for column in row)
        difference = row["rel_diff_paper"]
        if difference != "n/a" and abs(float(difference)) > 0.05:
            assert len(row["note"]) > 20, row["claim"]
    # The stability condition: met at β0' = 280 (small attitude), broken at 150.
    assert float(rows["steady-spin condition beta0'=280"]["simulated"]) > 0
    assert float(rows["steady-spin condition beta0'=150"]["simulated"]) < 0
    critical = float(rows["critical offset at beta0'=2"]["simulated"])
    assert 0.1 < critical < 2.0 and math.isfinite(critical)
