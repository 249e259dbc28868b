"""granflow from Python: configurations, runs, and studies as pandas DataFrames.

See docs/python.md. The simulation functions come from the compiled module _granflow;
load_study needs only pandas.
"""
import json
import os

from ._granflow import InputError, RunError, State, load, prepare, reversals, shear

__all__ = ["InputError", "RunError", "State", "Study", "load", "load_study", "prepare",
           "reversals", "shear"]


class Study:
    """A published report's data (reports/<study>/data, docs/report.md)."""

    def __init__(self, path):
        import pandas as pd

        data = os.path.join(path, "data")
        if not os.path.isfile(os.path.join(data, "state_points.csv")):
            raise InputError(f"{path}: no data/state_points.csv (is it a granflow report?)")
        self.path = path
        #: one row per variant x cell x state point
        # (round_trip: every number as written, to the last bit; pandas' default parser
        # can be one unit in the last place off)
        self.state_points = pd.read_csv(os.path.join(data, "state_points.csv"),
                                        float_precision="round_trip")
        #: one row per variant x cell x state point x time after the reversal
        self.series = pd.read_csv(os.path.join(data, "series.csv"), float_precision="round_trip")
        with open(os.path.join(data, "fits.json"), encoding="utf-8") as f:
            cells = json.load(f)["cells"]
        #: fitted parameters, one row per variant x cell, value/error/status columns
        self.fits = pd.DataFrame(
            [{"variant": c["variant"], "cell": c["cell"], "parameter": k, **v}
             for c in cells for k, v in c.items() if isinstance(v, dict)])

    def __repr__(self):
        return (f"Study({self.path!r}: {len(self.state_points)} state points, "
                f"{len(self.series)} series rows)")


def load_study(path):
    """The data of a published report directory (e.g. reports/quick) as DataFrames."""
    return Study(path)
