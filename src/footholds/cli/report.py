"""Plain-text summaries of results for the command line (no computation here)."""

from __future__ import annotations

import numpy as np


def table(rows: list[dict]) -> str:
    header = (
        f"{'#':>3}  {'name':<28} {'feasible':<8} {'status':<15} {'cost':>12} {'build ms':>9} {'solve ms':>9}  verified"
    )
    lines = [header, "-" * len(header)]
    for i, row in enumerate(rows):
        cost = f"{row['cost']:.4g}" if row["cost"] is not None else "-"
        verified = "-"
        if "verification" in row:
            v = row["verification"]
            verified = "yes" if v["ok"] else f"NO ({v['reason']})"
            if v["ok"] and not v["dense_ok"]:
                verified += " (at samples; violated between them)"
        name = (row.get("name") or "")[:28]
        lines.append(
            f"{i:>3}  {name:<28} {str(row['feasible']).lower():<8} {row['status']:<15} {cost:>12} "
            f"{row['build_time_s'] * 1e3:>9.2f} {row['solve_time_s'] * 1e3:>9.2f}  {verified}"
        )
    return "\n".join(lines)


def details(result, verification: dict | None) -> str:
    """A readable account of one problem and its answer."""
    problem = result.problem
    phases = " | ".join(f"{p.duration_s:.2f} s {' '.join(p.legs)}" for p in problem.phases)
    lines = [
        f"problem {problem.name or ''!r}: {problem.robot} {problem.mass_kg:.2f} kg, friction {problem.friction:g}, "
        f"max normal force {problem.max_normal_force_n or 'unbounded'}",
        f"  phases: {phases}",
        f"  CoM Bezier of degree {problem.curve_degree} ({', '.join(problem.boundary)} fixed at both ends), "
        f"angular {problem.angular}"
        + (f" (bound {problem.angular_bound_nm:g} N m)" if problem.angular == "bounded" else "")
        + f", constraints {problem.constraints}, {problem.samples_per_phase} samples per phase",
        f"verdict: {'FEASIBLE' if result.feasible else 'INFEASIBLE'} ({result.status}, solver {result.solver}, "
        f"{result.iterations} iterations)" + (f", cost {result.cost:.4g}" if result.feasible else ""),
    ]
    if result.feasible:
        start, end = result.com_position([0.0, problem.duration_s])
        acc = np.array([np.linalg.norm(result.com_position(s.t_s, 2)) for s in result.samples])
        peak = {}
        for s in result.samples:
            for leg, f in s.forces.items():
                peak[leg] = max(peak.get(leg, 0.0), float(f[2]))
        track = max(float(np.max(np.abs(s.l_dot - s.l_dot_ref))) for s in result.samples)
        l_dot = max(float(np.max(np.abs(s.l_dot))) for s in result.samples)
        lines += [
            f"  CoM {np.round(start, 3).tolist()} -> {np.round(end, 3).tolist()} m, peak |c''| {acc.max():.2f} m/s^2",
            "  peak vertical force: " + ", ".join(f"{leg} {v:.0f} N" for leg, v in peak.items()),
            f"  peak |L_dot| {l_dot:.2f} N m, peak |L_dot - L_dot_ref| {track:.2f} N m",
        ]
        if result.waypoint_offsets:
            moved = max(float(np.max(np.abs(c))) for c, _ in result.waypoint_offsets)
            lines.append(f"  way-points moved by up to {moved * 100:.1f} cm (enhanced states, nonlinear)")
    if verification is not None:
        v = verification
        lines.append(
            f"verification: {'ok' if v['ok'] else 'FAILED: ' + v['reason']} — at the samples: wrench residual "
            f"{v['max_wrench_residual']:.1e} N|N m, friction {v['max_friction_violation_n']:.1e} N, force bounds "
            f"{v['max_force_bound_violation_n']:.1e} N (tolerance {v['tolerance_n']:.1e} N); between them "
            f"({v['dense_times_checked']} times): best residual {v['dense_max_wrench_residual']:.1e}"
        )
        if not v["dense_ok"]:
            lines.append(
                "  (the constraints fail between the samples, which sampled mode does not promise; "
                "--constraints continuous makes them hold for every t)"
            )
    return "\n".join(lines)
