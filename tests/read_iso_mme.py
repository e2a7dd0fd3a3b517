"""Reads an ISO-MME export with pyisomme (a reader that is not SeatLab's) and prints, per channel,
the code, unit, sample count, first time, sampling interval and a few values, as JSON."""
import json
import sys

import pyisomme

iso = pyisomme.Isomme().read(sys.argv[1])
out = {}
for ch in iso.channels:
    data = ch.get_data()
    t = ch.data.index.to_numpy()
    out[str(ch.code)] = {
        "unit": str(ch.unit),
        "n": int(len(data)),
        "t0": float(t[0]),
        "dt": float(t[1] - t[0]),
        "t_last": float(t[-1]),
        "max": float(max(data)),
        "min": float(min(data)),
        "at_500": float(data[500]),
    }
print(json.dumps(out))
