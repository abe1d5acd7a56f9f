"""Campaigns from Python: the spec as a dict (the keys of a campaign YAML file) or a file, run
on the local engine; the table comes back as numpy columns."""

import csv
import os

import numpy as np

from ._dac import _run_campaign


def run_campaign(spec, out, workers=2, limit=None):
    """Runs a campaign (diagrams/campaign/campaign.h) into the folder `out` (its journal, table
    and summary are written there; an earlier campaign of the same name there is replaced).

    Returns a dict: the report's counts (total, ran, ok, errors, failures, complete,
    first_error), files, and table: a dict of column name -> numpy array (strings for the
    error column), one entry per finished run, by run index.
    """
    report = _run_campaign(spec if isinstance(spec, dict) else os.fspath(spec), os.fspath(out),
                           workers, limit)
    table_file = next(f for f in report["files"] if f.endswith(".csv"))
    with open(table_file, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    table = {}
    for k, name in enumerate(header):
        column = [r[k] for r in body]
        try:
            table[name] = np.array([float(v) if v != "" else np.nan for v in column])
        except ValueError:
            table[name] = np.array(column)
    report["table"] = table
    return report
