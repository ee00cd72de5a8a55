"""What ``footholds bench`` prints: the speed targets next to the measured figures, and the report."""

from __future__ import annotations

TARGETS_MS = {
    "convex_patch_ms": 50.0,
    "nonlinear_candidate_ms": 10.0,
    "nonlinear_cycle_ms": 20.0,
    "planning_step_ms": 20.0,
    "convex_cycle_ms": 5.0,  # one crawl cycle on the stairs, problems met new
    "stairs_patch_convex_ms": 30.0,  # the 15 x 15 stairs patch of one leg (footholds patch)
    "stairs_patch_nonlinear_ms": 1000.0,
    "geometry_31_ms": 5.0,  # the geometric checks of a 31 x 31 stairs patch
}
"""The speed targets [ms]: MPC rates on a 2-core machine."""


TARGET_MEMORY_MB = 300.0


TARGET_CCROC_RATIO = 2.0
"""C-CROC's time over ours on the same problems, for a patch and for a list through ``check``."""

TARGET_CCROC_SINGLE_RATIO = 1.0
"""C-CROC's time over ours for one problem per call, met new."""

TARGET_LOOP_OVER_PHYSICS = 1.0 / 8.0
"""The closed loop's speed over bare physics (the same model stepped without a controller)."""


def targets(report: dict) -> list[dict]:
    """The speed targets next to the measured figures."""
    rows = []

    def add(name, measured, target, smaller_is_better=True):
        met = None if measured is None else (measured <= target if smaller_is_better else measured >= target)
        rows.append({"target": name, "goal": target, "measured": measured, "met": met})

    patch = report["convex_patch"]
    full_size = not report.get("quick", False)  # --quick times a 9 x 9 patch: not the target's figure
    add(
        "15x15 convex patch, default mode [ms]",
        patch["patch_parallel_ms"] if full_size else None,
        TARGETS_MS["convex_patch_ms"],
    )
    cc = report["ccroc"]
    ratio = cc["patch_ms"] / patch["patch_parallel_ms"] if cc.get("available") else None
    add("C-CROC patch time / ours (default mode)", ratio, TARGET_CCROC_RATIO, smaller_is_better=False)
    listed = cc.get("check_list", {}) if cc.get("available") else {}
    add(
        "C-CROC sweep time / check(list)",
        cc["patch_ms"] / listed["check_list_ms"] if listed else None,
        TARGET_CCROC_RATIO,
        smaller_is_better=False,
    )
    add(
        "C-CROC / check(one problem, met new)",
        listed["ccroc_single_ms"] / listed["single_ms"] if "ccroc_single_ms" in listed else None,
        TARGET_CCROC_SINGLE_RATIO,
        smaller_is_better=False,
    )
    add(
        "nonlinear per warm-started candidate [ms]",
        report["nonlinear"]["candidate_warm_ms"],
        TARGETS_MS["nonlinear_candidate_ms"],
    )
    add("nonlinear per crawl cycle [ms]", report["nonlinear"]["cycle_ms"], TARGETS_MS["nonlinear_cycle_ms"])
    add("one planning step [ms]", report["planning_step"]["total_ms"], TARGETS_MS["planning_step_ms"])
    geometric = report.get("geometry", {}).get("sizes", {}).get("31")
    add(
        "geometric checks, 31x31 stairs patch [ms]",
        geometric["ms"] if geometric else None,
        TARGETS_MS["geometry_31_ms"],
    )
    if "advisor" in report:  # at most the planning step's time, timed in turn with it
        add(
            "FootholdAdvisor.advise on the stairs [ms]",
            report["advisor"]["advise_ms"],
            report["advisor"].get("planning_step_ms", report["planning_step"]["total_ms"]),
        )
    add("peak memory of a patch sweep [MB]", report["memory"]["patch_peak_rss_mb"], TARGET_MEMORY_MB)
    n = report["nonlinear"]
    add("convex crawl cycle [ms]", n.get("cycle_convex_ms"), TARGETS_MS["convex_cycle_ms"])
    sp = report.get("stairs_patch", {})
    add("stairs patch, convex [ms]", sp.get("convex_ms"), TARGETS_MS["stairs_patch_convex_ms"])
    add("stairs patch, trot, convex [ms]", sp.get("trot_convex_ms"), TARGETS_MS["stairs_patch_convex_ms"])
    add("stairs patch, nonlinear [ms]", sp.get("nonlinear_ms"), TARGETS_MS["stairs_patch_nonlinear_ms"])
    if "closed_loop" in report:
        add(
            "closed loop / bare physics (speed)",
            report["closed_loop"]["loop_over_physics"],
            TARGET_LOOP_OVER_PHYSICS,
            smaller_is_better=False,
        )
    return rows


def _solvers(counts: dict) -> str:
    """``{"cwc": 20}`` as "cwc 20"."""
    return ", ".join(f"{name} {count}" for name, count in sorted(counts.items())) or "-"


def _runs(values) -> str:
    """Timed runs [ms] as a short list ("?" where the report predates them)."""
    return "/".join(f"{v:.0f}" for v in values) if values else "?"


def _settled_line(patch: dict) -> str:
    """What settled the patch's sub-horizon solves, and the cost of the wrench-space QP alone."""
    settled = ", ".join(f"{k} {v}" for k, v in patch["settled_by"].items())
    line = f"cell by cell, settled by: {settled}"
    if "wrench_space_per_candidate_ms" in patch:
        line += f"; every cell through the wrench-space QP (DAQP): {patch['wrench_space_per_candidate_ms']:.2f} ms/candidate"
    if "patch_agrees" in patch:
        line += f"; the screened patch agrees on {patch['patch_agrees']}/{patch['candidates']}"
    return line


def format_report(report: dict) -> str:
    """The human-readable table of :func:`run`'s report."""
    m = report.get("machine", {})
    lines = [
        f"machine: {m.get('cpu') or 'unknown CPU'}, {m.get('cpus')} cores, AVX-512 {'yes' if m.get('avx512') else 'no'}, "
        f"Python {m.get('python')}, footholds {report.get('footholds')}, robot {report.get('robot', 'hyq')}"
    ]
    p = report["convex_patch"]
    s = p["straightforward"]
    lines += [
        f"convex patch, {p['candidates']} RF landing candidates, default mode "
        f"({p['mode']['angular']}, {p['mode']['constraints']}, degree {p['mode']['degree']}, "
        f"f_max {p['mode']['max_normal_force_n']} N), {p['feasible']} feasible:",
        f"  fast path     {p['per_candidate_ms']:8.2f} ms/candidate  patch {p['patch_serial_ms']:8.1f} ms (cell by cell, 1 core)"
        f"  {p['patch_parallel_ms']:8.1f} ms (evaluate_patch: screened, {p['workers']} workers allowed)",
        f"  {_settled_line(p)}",
        f"  straightforward {s['per_candidate_ms']:6.2f} ms/candidate  -> {s['per_candidate_ms'] / p['per_candidate_ms']:.1f}x;"
        f" verdicts agree {s['verdicts_agree']}/{s['candidates']}",
    ]
    c = report["ccroc"]
    if c.get("available"):
        o = c["ours_same_problems"]
        lines += [
            f"C-CROC (hpp-bezier-com-traj) on the same {c['candidates']} candidates in its terms (L_dot 0, no f_max, "
            f"degree 6, continuous): verdicts agree {c['verdicts_agree']}/{c['candidates']}",
            f"  C-CROC        {c['per_candidate_ms']:8.2f} ms/candidate (solve {c['per_candidate_solve_ms']:.2f})  patch "
            f"{c['patch_ms']:8.1f} ms ({c['patch_shared_cones_ms']:.1f} ms with shared cones)",
            f"  ours, same    {o['per_candidate_ms']:8.2f} ms/candidate  patch {o['patch_serial_ms']:8.1f} ms (cell by cell, 1 core)"
            f"  {o['patch_parallel_ms']:8.1f} ms (evaluate_patch: screened, {o['workers']} workers allowed)",
            f"  {_settled_line(o)}",
            f"  C-CROC patch / ours on its problems: {c['patch_ms'] / o['patch_parallel_ms']:.2f}x (evaluate_patch), "
            f"{c['patch_ms'] / o['patch_serial_ms']:.2f}x (cell by cell)",
            f"  C-CROC patch / ours default-mode patch (evaluate_patch): {c['patch_ms'] / p['patch_parallel_ms']:.2f}x",
        ]
        listed = c["check_list"]
        single = (
            f", C-CROC {listed['ccroc_single_ms']:.2f} ms -> {listed['ccroc_single_ms'] / listed['single_ms']:.2f}x"
            if "ccroc_single_ms" in listed
            else ""
        )
        lines += [
            f"  footholds.check(list) on the same {listed['problems']}: {listed['check_list_ms']:.1f} ms -> C-CROC / "
            f"check {c['patch_ms'] / listed['check_list_ms']:.2f}x (verdicts agree {c['check_list_verdicts_agree']}; "
            f"medians of {len(listed.get('check_list_runs_ms', [0]))} runs each, in turn: ours "
            f"{_runs(listed.get('check_list_runs_ms'))}, C-CROC {_runs(c.get('patch_runs_ms'))} ms)",
            f"  one problem per call, met new: check {listed['single_ms']:.2f} ms{single} "
            f"(answered by {_solvers(listed.get('single_solvers', {}))})",
        ]
        if "different" in listed:
            d = listed["different"]
            versus = f" -> C-CROC / check {d['ccroc_ms'] / d['check_ms']:.2f}x" if "ccroc_ms" in d else ""
            lines.append(
                f"  the {d['problems']} made all different (final CoM moved): check {d['check_ms']:.0f} ms on "
                f"{d['processes']} processes ({d['check_one_process_ms']:.0f} ms in one), C-CROC "
                f"{d.get('ccroc_ms', float('nan')):.0f} ms{versus}"
            )
    else:
        lines.append(f"C-CROC: not installed ({c['install']})")
    st = report["paper_stack"]
    if st.get("available"):
        lines += [
            f"paper's stack, rebuilt per solve: CVXPY + {st['solver']} {st['cvxpy_per_solve_ms']:.1f} ms/solve "
            f"(ours {s['per_candidate_ms']:.2f} straightforward, {p['per_candidate_ms']:.2f} fast -> "
            f"{st['cvxpy_per_solve_ms'] / p['per_candidate_ms']:.0f}x; verdicts agree {st['verdicts_agree']}/{st['problems']}); "
            f"NLP rebuilt {st['nonlinear_rebuilt_per_solve_ms']:.0f} ms/solve; paper {st['paper_s']['convex']} s / "
            f"{st['paper_s']['nonlinear']} s",
        ]
    else:
        lines.append(f"paper's stack: cvxpy not installed ({st['install']})")
    n = report["nonlinear"]
    lines += [
        f"nonlinear: {n['candidate_warm_ms']:.1f} ms per warm-started candidate ({n['candidate_warm_iterations']:.0f} it), "
        f"{n['cycle_ms']:.1f} ms per crawl cycle on stairs ({n['cycle_subhorizons']} sub-horizons, "
        f"{n['cycle_iterations']:.0f} it; NLP rebuilt {st.get('nonlinear_rebuilt_per_solve_ms', float('nan')):.0f} ms); "
        f"convex {n['cycle_convex_ms']:.1f} ms per crawl cycle (cycles of its own, met new; first cycle, its "
        f"structure's assembler made: {n.get('cycle_convex_first_call_ms', float('nan')):.0f} ms)",
        f"  the cycle's NLP built once (structure): {n['cycle_nlp_build_ms']:.0f} ms; first call, build included: "
        f"{n['cycle_first_call_ms']:.0f} ms; stored, loaded by the next process: "
        f"{n.get('cycle_nlp_load_ms', float('nan')):.0f} ms, its first call "
        f"{n.get('cycle_first_call_stored_ms', float('nan')):.0f} ms",
    ]
    if "geometry" in report:
        g = report["geometry"]
        sizes = ", ".join(
            f"{k} x {k}: {v['ms']:.1f} ms ({v['safe_cells']} of {v['cells']} safe)" for k, v in g["sizes"].items()
        )
        lines.append(f"geometric checks (stairs RF): {sizes}; planning their horizon {g['plan_setup_ms']:.1f} ms")
    ps = report["planning_step"]
    lines += [
        f"planning step (stairs RF, {ps['safe_cells']} safe cells, {ps['subhorizons']} affected sub-horizons): "
        f"median {ps['total_ms']:.0f} ms (max {ps['total_max_ms']:.0f}) over {ps['steps']} steps; of it nearest-first "
        f"convex with re-check {ps['convex_search_ms']:.0f} (at most {ps['cells_checked']} cells; same choice as the full "
        f"map: {ps['same_selection_as_full_map']}) and nonlinear over {ps['refined_subhorizons']} sub-horizons "
        f"{ps['nonlinear_refinement_ms']:.0f} ({ps['refined_feasible']}/{ps['steps']} feasible)",
        f"  the full map of that patch ({ps['workers']} workers): {ps['full_map_convex_ms']:.0f} ms, "
        f"{ps['full_map_feasible_cells']} feasible",
    ]
    if "advisor" in report:
        ad = report["advisor"]
        lines.append(
            f"FootholdAdvisor.advise (stairs, {', '.join(ad['legs'])}): median {ad['advise_ms']:.0f} ms (max "
            f"{ad['advise_max_ms']:.0f}) over {ad['steps']} calls, {ad['verified']} verified"
            + (
                f"; planning steps in turn with them: {ad['planning_step_ms']:.0f} ms"
                if "planning_step_ms" in ad
                else ""
            )
        )
    sp = report["stairs_patch"]
    nonlinear_patch = (
        "not run (--quick)"
        if sp["nonlinear_ms"] is None
        else (
            f"nonlinear {sp['nonlinear_ms']:.0f} ms ({sp['nonlinear_feasible']} feasible; making its NLPs included: "
            f"{sp.get('nonlinear_nlps_loaded', 0)} loaded, {sp.get('nonlinear_nlps_built', 0)} built)"
        )
    )
    lines.append(
        f"stairs patch (footholds patch: RF, {sp['safe_cells']} safe cells x {sp['subhorizons']} sub-horizons, "
        f"{sp['workers']} workers): convex {sp['convex_ms']:.0f} ms ({sp['convex_feasible']} feasible), {nonlinear_patch}; "
        f"the trot's: convex {sp.get('trot_convex_ms', float('nan')):.0f} ms ({sp.get('trot_safe_cells', 0)} safe cells)"
    )
    if "convex_settled_by" in sp:
        settled = ", ".join(f"{k} {v}" for k, v in sp["convex_settled_by"].items())
        lines.append(
            f"  its sub-horizon QPs settled by: {settled}; cells solved in full agree: "
            f"{sp['straightforward']['agree']}/{sp['straightforward']['cells']}"
        )
    sc = report["scaling"]
    lines.append(
        "scaling, candidates -> serial ms: "
        + ", ".join(f"{r['candidates']}: {r['serial_ms']:.0f}" for r in sc["by_candidates"])
    )
    lines.append(
        "scaling, sub-horizons (switches) -> convex / nonlinear ms: "
        + ", ".join(
            f"{r['subhorizons']} ({r['contact_switches']}): {r['convex_ms']:.0f} / {r['nonlinear_ms']:.0f}"
            for r in sc["by_horizon"]
        )
    )
    cal = report.get("calibration")
    if cal:
        b, a = cal["before"], cal["after"]
        lines.append(
            f"calibration (the machine's speed; larger = slower): one QP solve {b['qp_solve_ms']:.2f} ms "
            f"before, {a['qp_solve_ms']:.2f} after; one QP build {b['qp_build_ms']:.2f} / {a['qp_build_ms']:.2f} ms"
        )
    m = report["memory"]
    lines.append(
        f"peak memory, stairs patch in a fresh process: {m['patch_peak_rss_mb']:.0f} MB "
        f"(workers {m['worker_peak_rss_mb']:.0f} MB each at most)"
    )
    if "closed_loop" in report:
        cl = report["closed_loop"]
        split = ", ".join(f"{name.removesuffix('_s')} {ms:.0f}" for name, ms in cl["split_ms"].items())
        lines += [
            f"closed loop (crawl, flat, {cl['simulated_s']:.1f} s simulated): {cl['loop_ms']:.0f} ms, "
            f"{cl['real_time_factor']:.2f}x real time; bare physics (the same model, no controller) "
            f"{cl['bare_physics_ms']:.0f} ms, {cl['bare_physics_real_time_factor']:.1f}x -> loop / physics "
            f"{cl['loop_over_physics']:.3f}",
            f"  split [ms]: {split}",
        ]
    lines.append("")
    lines.append(f"{'target':48} {'goal':>8} {'measured':>10}  met")
    for row in report["targets"]:
        measured = "-" if row["measured"] is None else f"{row['measured']:.3g}"
        met = "n/a" if row["met"] is None else ("yes" if row["met"] else "NO")
        lines.append(f"{row['target']:48} {row['goal']:8.3g} {measured:>10}  {met}")
    return "\n".join(lines)
