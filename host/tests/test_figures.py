"""Every figure meeso writes is a notebook figure: a title naming the mode and its
parameters, units on the axes, labelled or shared time axes, legends clear of the data.

The figures are checked as they are saved (`notebook_figures.save` is wrapped), with
matplotlib's rendered extents (`layout_problems`); that check is itself shown to fail
on a figure with a legend over its data and on one without units.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import pytest
from matplotlib.figure import Figure
from meeso import notebook_figures
from meeso.notebook_figures import layout_problems

if TYPE_CHECKING:
    from conftest import Cli

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def saved(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[tuple[str, list[str]]]]:
    """(title, layout problems) of each figure saved while the test runs."""
    seen: list[tuple[str, list[str]]] = []
    original = notebook_figures.save

    def checking_save(fig: Figure, path: Any, dpi: int = 110) -> None:
        title = " | ".join([fig.get_suptitle(), *(a.get_title() for a in fig.axes)])
        seen.append((title, layout_problems(fig)))
        original(fig, path, dpi)

    monkeypatch.setattr(notebook_figures, "save", checking_save)
    import meeso_sim.figures

    monkeypatch.setattr(meeso_sim.figures, "save", checking_save)
    yield seen


def test_the_check_finds_a_legend_over_data_and_missing_units() -> None:
    fig, ax = plt.subplots()
    ax.plot([0, 1, 2, 3], [1.0] * 4, label="flat line under the legend")
    ax.legend(loc="center")
    ax.set_ylabel("volts")  # no unit in parentheses
    problems = layout_problems(fig)
    plt.close(fig)
    assert any("no title" in p for p in problems)
    assert any("has no unit" in p for p in problems)
    assert any("no x label" in p for p in problems)
    assert any("legend covers data" in p for p in problems)


def test_telemetry_plot(cli: Cli, tmp_path: Path, saved: list[tuple[str, list[str]]]) -> None:
    assert cli("square", "--amplitude", "2.5", "--phase", "90").code == 0
    out = tmp_path / "run.csv"
    r = cli("stream", "--duration", "1", "--rate", "200", "--out", str(out), "--plot")
    assert r.code == 0, r.err
    assert (tmp_path / "run.png").stat().st_size > 0
    [(title, problems)] = saved
    assert problems == []
    assert "SQUARE amplitude_v=2.5 phase_deg=90 duty=0.5" in title and "200 Hz" in title


def test_trace_plot_of_the_delay_law_has_the_residual_panel(
    tmp_path: Path, saved: list[tuple[str, list[str]]], native_lib: str
) -> None:
    from meeso.tools.plot import plot_file
    from meeso_sim.scenario import run_scenario

    sc = json.loads((REPO / "sim/scenarios/delay_law_1hz.json").read_text())
    sc["duration_s"] = 8.0
    trace = run_scenario(sc, tmp_path, progress=False)
    png = plot_file(trace)
    assert png == tmp_path / "trace.png"
    [(title, problems)] = saved
    assert problems == []
    assert "DELAY delay_samples=250 amplitude_v=3.0" in title and "1 Hz" in title
    assert "firmware minus Eq. 11" in title  # the residual panel's title
    assert "a different level in 0.0 % of ticks" in title  # k = 250 at 1 Hz is Eq. 11


def test_plot_refuses_a_binary_file_with_a_message(tmp_path: Path, cli_nobench: Cli) -> None:
    blob = tmp_path / "blob.csv"
    blob.write_bytes(bytes(range(256)) * 4)
    r = cli_nobench("plot", str(blob), port=False)
    assert r.code == 2
    assert "not a text CSV" in r.err and "Traceback" not in r.err


def test_sweep_plot_has_ci_bands_and_says_what_it_sweeps(
    tmp_path: Path, saved: list[tuple[str, list[str]]]
) -> None:
    from meeso_sim.experiments import scenarios_for
    from meeso_sim.figures import plot_sweep

    specs = scenarios_for("square", None, [0.0, 270.0])
    xs = [2.0, 6.0, 10.0, 14.0]
    results = {
        "controller": "ideal",
        "duration_s": 60.0,
        "scenarios": [
            {
                "trials": 30,
                "speed_profile": {
                    "x_mm": xs,
                    "mean_mm_s": [2.0 + i - 0.1 * j for j in range(4)],
                    "ci95_mm_s": [0.2] * 4,
                },
            }
            for i, _ in enumerate(specs)
        ],
    }
    fig_path = plot_sweep(results, specs, tmp_path / "fig4_square.png")
    assert fig_path.stat().st_size > 0
    [(title, problems)] = saved
    assert problems == []
    assert "square law, Eq. 11" in title and "φ = 0, 270 deg" in title and "30 trials" in title


def test_table1_figure(tmp_path: Path, saved: list[tuple[str, list[str]]]) -> None:
    from meeso.demo import _table1_figure
    from meeso_sim.experiments import PAPER_TABLE1

    class FakeTable:
        trials = 5

        def row(self, method: str, dist: str) -> dict[str, float]:
            return {"mean": float(dist) / 2, "ci95": 1.0}

    _table1_figure(FakeTable(), PAPER_TABLE1, tmp_path / "table1.png")
    [(title, problems)] = saved
    assert problems == []
    assert "Table 1" in title


def test_doc_figure_of_the_delay_law(tmp_path: Path, saved: list[tuple[str, list[str]]]) -> None:
    from meeso_sim.doc_figures import plot_delay_check

    plot_delay_check(tmp_path / "delay_law_check.png")
    [(title, problems)] = saved
    assert problems == []
    assert "DELAY law (samples=250" in title and "φ = 3π/2" in title
