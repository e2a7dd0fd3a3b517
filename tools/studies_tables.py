"""Prints the markdown tables of docs/studies.md from sweep and run outputs.

Usage (after the commands in docs/studies.md): python3 tools/studies_tables.py out/studies
"""
import csv
import json
import sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/studies")


def rows(name):
    lines = [l for l in (root / name / "results.csv").read_text().splitlines() if not l.startswith("#")]
    return list(csv.DictReader(lines))


def corr(name):
    return list(csv.DictReader((root / name / "correlation.csv").read_text().splitlines()))


def f(x, d=1):
    return "—" if x in (None, "") else f"{float(x):.{d}f}"


def hic36_key(r):
    """HIC36 column: the left rear passenger's on the two-occupant bench, else the lone occupant's."""
    return "rear_left: hic36 [-]" if "rear_left: hic36 [-]" in r[0] else "hic36 [-]"


out = []
# Seed 002
G0 = 9.80665
out.append("| belt on | k [kN/m] | c [N·s/m] | HIC15 | head peak [g] | cushion Fz peak [kN] | guide peak [kN] | spring+damper+stop peak [kN] | travel down / up [mm] | head rotation rel. thorax peak [°] |")
out.append("|---|---|---|---|---|---|---|---|---|---|")
for cfg in ["seat", "vehicle"]:
    for x in rows(f"seed002_belt_on_{cfg}"):
        out.append(
            f"| {cfg} | {float(x['seat.suspension.stiffness_n_per_m']) / 1e3:g} | {float(x['seat.suspension.damping_n_s_per_m']):g} | "
            f"{f(x['hic15 [-]'])} | {f(float(x['max head.acc.vehicle.res [m/s^2]']) / G0)} | "
            f"{f(float(x['max contact.cushion.total.vehicle.z [N]']) / 1e3, 2)} | {f(float(x['max seat.guide.force.res [N]']) / 1e3, 2)} | "
            f"{f(float(x['absmax seat.suspension.force [N]']) / 1e3, 2)} | "
            f"{f(-float(x['min seat.suspension.disp [m]']) * 1e3)} / {f(float(x['max seat.suspension.disp [m]']) * 1e3)} | "
            f"{f(float(x['absmax head.rot_rel_thorax.y [rad]']) * 57.29578)} |"
        )
rep = json.loads((root / "seed002_rigid_seat" / "report.json").read_text())
pk = {p["channel"]: p for p in rep["peaks"]}
hic15 = next(x["value"] for x in rep["criteria"]["rows"] if x["criterion"] == "hic15")
rot = max(abs(pk["head.rot_rel_thorax.y"]["max"]), abs(pk["head.rot_rel_thorax.y"]["min"]))
out.append(
    f"| seat, no suspension | — | — | {f(hic15)} | {f(pk['head.acc.vehicle.res']['max'] / G0)} | "
    f"{f(pk['contact.cushion.total.vehicle.z']['max'] / 1e3, 2)} | — | — | — | {f(rot * 57.29578)} |"
)
out.append("")
# Seed 004, Table 1
r = rows("seed004_table1_headrest")
c = corr("seed004_table1_headrest")
K = "seat.headrest.law.Linear.stiffness_n_per_m"
T = "seat.headrest.tilt_deg"
B = "seat.backrest_angle_deg"
out.append("| stiffness | tilt | HIC36 OP55 (35°) | OP65 (25°) | OP75 (15°) | r(HIC36, OP) ours | paper |")
out.append("|---|---|---|---|---|---|---|")
paper1 = [-0.955, -0.842, -0.866, -1.000, -0.101, -1.000, -0.933, -0.929, -0.123, -0.240, -0.840, -0.817, -0.548, -0.569, -0.986, -0.852]
i = 0
for k in ["20000", "15000", "10000", "5000"]:
    for t in ["0", "5", "10", "15"]:
        h = {x[B]: x[hic36_key(r)] for x in r if x[K] == k and x[T] == t}
        g = [x for x in c if x["group"] == f"{K}={k}; {T}={t}" and x["parameter"] == B and x["criterion"] == hic36_key(r)]
        rr = -float(g[0]["pearson_r"]) if g and g[0]["pearson_r"] else None
        out.append(f"| {k} N/m | {t}° | {f(h.get('35'))} | {f(h.get('25'))} | {f(h.get('15'))} | {f(rr, 3)} | {paper1[i]:+.3f} |")
        i += 1
out.append("")
# Seed 004, Table 2
r = rows("seed004_table2_seat")
c = corr("seed004_table2_seat")
S = "seat.cushion_angle_deg"
paper2 = [0.530, -0.898, 0.264, -0.680, -0.134, -0.561, -0.085, 0.526, -0.735, 0.653, -0.103, -0.718]
out.append("| seat tilt | backrest | HIC36 A0 | A1 | A2 | A3 | r(HIC36, A0→A3) ours | paper |")
out.append("|---|---|---|---|---|---|---|---|")
i = 0
for s in ["0", "5", "10", "15"]:
    for b, op in [("35", "OP55"), ("25", "OP65"), ("15", "OP75")]:
        h = {x[K]: x[hic36_key(r)] for x in r if x[S] == s and x[B] == b}
        g = [x for x in c if x["group"] == f"{S}={s}; {B}={b}" and x["parameter"] == K and x["criterion"] == hic36_key(r)]
        rr = -float(g[0]["pearson_r"]) if g and g[0]["pearson_r"] else None
        vals = " | ".join(f(h.get(k)) for k in ["20000", "15000", "10000", "5000"])
        out.append(f"| s{s} | {op} | {vals} | {f(rr, 3)} | {paper2[i]:+.3f} |")
        i += 1
out.append("")
# Seed 003
r = rows("seed003_school_bus")
paper3 = [(35.48, 343.610, 0.7458, 0.7856), (28.06, 283.110, 0.6416, 0.7946), (25.53, 311.018, 0.8278, 0.8775), (26.50, 259.372, 0.6741, 0.6012), (24.00, 295.075, 0.8117, 0.8608)]
out.append("| option | anchor Δx | cushion | chest 3 ms [g] ours / paper | HIC36 ours / paper | femur [kN] ours (worse of L/R) / paper L, R |")
out.append("|---|---|---|---|---|---|")
names = ["baseline", "1", "2", "3", "4"]
for x, p, n in zip(r, paper3, names):
    dx = (float(x["belts[0].path[0].Anchor.Seat[0]"]) + 30.0) / 10.0
    out.append(
        f"| {n} | {dx:.0f} cm | {x['seat.cushion_angle_deg']}° | {f(x['chest_3ms [g]'])} / {p[0]} | {f(x['hic36 [-]'], 0)} / {p[1]:.0f} | "
        f"{f(float(x['femur_compression [N]']) / 1e3, 2)} / {p[2]}, {p[3]} |"
    )
out.append("")
# Seed 001
for name, col, label, scale in [
    ("seed001_stiffness", "belts[0].stiffness_scale", "stiffness scale", 1.0),
    ("seed001_pretensioner", "belts[0].retractor.pretensioner.force_limit_n", "pretensioner limit [N]", 1.0),
]:
    r = rows(name)
    keys = [k for k in r[0] if k.startswith("belt_force")]
    out.append(f"| {label} | HIC15 | HIC36 | Nij | Nij 1st / 2nd peak | chest 3 ms [g] | chest deflection [mm] | VC [m/s] | belt on chest L / R [kN] | airbag peak [kPa] | airbag on head / chest [kN] | " + " | ".join(k.replace("belt_force [N] ", "belt ") + " [kN]" for k in keys) + " |")
    out.append("|---" * (11 + len(keys)) + "|")
    for x in r:
        out.append(
            f"| {float(x[col]) * scale:g} | {f(x['hic15 [-]'], 0)} | {f(x['hic36 [-]'], 0)} | {f(x['nij [-]'], 2)} | "
            f"{f(x['nij_first_peak [-]'], 2)} / {f(x['nij_second_peak [-]'], 2)} | {f(x['chest_3ms [g]'])} | "
            f"{f(x['chest_deflection [mm]'])} | {f(x['viscous_criterion [m/s]'], 2)} | "
            f"{f(float(x['max belt.left.force.thorax [N]']) / 1e3, 1)} / {f(float(x['max belt.right.force.thorax [N]']) / 1e3, 1)} | "
            f"{f(float(x['max airbag.driver.pressure [Pa]']) / 1e3, 0)} | "
            f"{f(float(x['max airbag.driver.force.head [N]']) / 1e3, 2)} / {f(float(x['max airbag.driver.force.thorax [N]']) / 1e3, 2)} | "
            + " | ".join(f(float(x[k]) / 1e3, 2) for k in keys)
            + " |"
        )
    out.append("")
# Seed 000
def crit(report, name):
    return next((x["value"] for x in report["criteria"]["rows"] if x["criterion"] == name), None)
out.append("| belt | head peak [g] | chest 3 ms [g] | chest deflection [mm] | pelvis peak [g] | lap belt peak [kN] | head rotation forward [°] |")
out.append("|---|---|---|---|---|---|---|")
for s in ["seed000_05f_viscoelastic", "seed000_05f_constant_force"]:
    rep = json.loads((root / s / "report.json").read_text())
    hl = dict(rep["headline"])
    lap = max((v for k, v in rep["headline"] if "lap" in k), default=None)
    out.append(
        f"| {s.split('_')[-1]} | {f(hl.get('head resultant acceleration [g]'))} | {f(crit(rep, 'chest_3ms'))} | "
        f"{f(crit(rep, 'chest_deflection'))} | {f(hl.get('pelvis resultant acceleration [g]'))} | {f(lap, 2)} | {f(crit(rep, 'head_rotation_forward'))} |"
    )
print("\n".join(out))
