"""What `robosim fk` prints of a pose report: the table, CSV rows and JSON."""

from __future__ import annotations

from ..numbers import clean, fixed_decimals

TABLE_UNITS = "(x y z in m; roll pitch yaw in degrees, about fixed x, y, z as URDF's rpy)"


def render_table(report: dict) -> str:
    links = report["links"]
    w = max([4, *(len(n) for n in links)])
    lines = [f"{'link':<{w}}  {'x':>10} {'y':>10} {'z':>10}  {'roll':>8} {'pitch':>8} {'yaw':>8}"]
    for name, p in links.items():
        x, y, z = (clean(c) for c in p["xyz"])
        r, pi, ya = (clean(c) for c in p["rpy"])
        lines.append(
            f"{name:<{w}}  {x:>10.6f} {y:>10.6f} {z:>10.6f}  {r:>8.3f} {pi:>8.3f} {ya:>8.3f}"
        )
    lines.append(TABLE_UNITS)
    loops = report.get("loops")
    if loops:
        closed = ", ".join(
            f"{name} (gap {c['gap']:.2g} m)" for name, c in loops["closures"].items()
        )
        lines.append(
            f"(loops closed: {closed}; passive joints solved: {', '.join(loops['passive'])})"
        )
    jac = report.get("jacobian")
    if jac:
        cols = jac["columns"]
        cw = max([9, *(len(c) for c in cols)])
        lines += [
            "",
            f"jacobian of {jac['frame']} ({jac['reference']}; per rad or m of each joint)",
        ]
        lines.append("    " + " ".join(f"{c:>{cw}}" for c in cols))
        for label, row in zip(("vx", "vy", "vz", "wx", "wy", "wz"), jac["matrix"]):
            lines.append(f"{label:<4}" + " ".join(f"{fixed_decimals(v, 6):>{cw}}" for v in row))
    return "\n".join(lines)


def render_csv(report: dict) -> str:
    import csv  # here, not above: the table, the usual output, needs neither module
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["link", "x", "y", "z", "roll", "pitch", "yaw", "qx", "qy", "qz", "qw"])
    for name, p in report["links"].items():
        w.writerow([name, *(repr(clean(c)) for c in (*p["xyz"], *p["rpy"], *p["quat"]))])
    return buf.getvalue()


def render_json(report: dict) -> str:
    import json

    return json.dumps(report, indent=2)
