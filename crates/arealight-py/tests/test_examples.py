"""The Python examples run, and the Monte Carlo one converges to arealight's values.

The example's estimator samples the light's area in numpy, written without
arealight: an RMS error that falls as N^(-1/2) down to N = 4096 means the
exact values are the estimator's limit (a bias would flatten the curve).
"""

import re
import subprocess
import sys

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def test_mc_convergence_falls_as_one_over_root_n():
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "mc_convergence.py"), "--points", "200", "--exponent", "24"],
        capture_output=True, text=True, timeout=600, check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    slopes = dict(re.findall(r"RMS error (\w)\) against log N: (-?[0-9.]+)", done.stdout))
    assert set(slopes) == {"D", "S"}, done.stdout
    for name, slope in slopes.items():
        assert -0.62 < float(slope) < -0.38, (name, slope, done.stdout)
    rows = re.findall(r"^\s+(\d+)\s+(\S+)\s+(\S+)$", done.stdout, flags=re.M)
    assert [int(r[0]) for r in rows] == [2**k for k in range(13)]
    # At N = 4096 the error is about 64 times smaller than at N = 1.
    for column in (1, 2):
        assert float(rows[-1][column]) < float(rows[0][column]) / 20, rows
