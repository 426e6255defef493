"""The benchmark's targets, its verdicts against them and its plain-text table, from the report
`bench.run_benchmark` returns."""

from __future__ import annotations

#: Targets on the 2-core reference machine.
TARGET_STEP_RATIO = 1.6          # full simulation / bare mj_step loop, per step (never > 2)
TARGET_REAL_TIME_FACTOR = 300.0  # simulated s per wall s on one core at the default step
TARGET_SCALING = 0.9             # N workers >= 0.9 N x one worker
TARGET_PARETO_S = 60.0           # the default `seatrig pareto`, whole command, median of 3 seeds
TARGET_PARETO_EVALUATIONS = 800  # ... with at most 800 evaluations
TARGET_MEMORY_1H_MB = 2048.0     # a 1 h record at 1 kHz: "well under 2 GB"


def check_targets(report: dict) -> dict:
    """Each target with the measured value and whether it is met (None: not measured)."""
    step, through, pareto = report["step_cost"], report["throughput"], report["pareto"]
    longest = max(report["durations"], key=lambda row: row["duration_s"])
    one_hour = longest["peak_rss_mb"] if longest["duration_s"] >= 3600.0 else None
    return {
        "step_ratio_le_1.6": {"value": step["ratio"], "target": TARGET_STEP_RATIO, "met": step["ratio"] <= TARGET_STEP_RATIO},
        "real_time_factor_ge_300": {"value": step["real_time_factor"], "target": TARGET_REAL_TIME_FACTOR,
                                    "met": step["real_time_factor"] >= TARGET_REAL_TIME_FACTOR},
        "scaling_ge_0.9N": {"value": through["efficiency"], "target": TARGET_SCALING,
                            "met": through["efficiency"] >= TARGET_SCALING},
        "pareto_le_60s": {"value": pareto["wall_s"], "target": TARGET_PARETO_S,
                          "met": None if pareto["wall_s"] is None else pareto["wall_s"] <= TARGET_PARETO_S},
        "pareto_evaluations_le_800": {"value": pareto.get("evaluations"), "target": TARGET_PARETO_EVALUATIONS,
                                      "met": None if pareto.get("evaluations") is None
                                      else pareto["evaluations"] <= TARGET_PARETO_EVALUATIONS},
        "memory_1h_lt_2GB": {"value": one_hour, "target": TARGET_MEMORY_1H_MB,
                             "met": None if one_hour is None else one_hour < TARGET_MEMORY_1H_MB},
    }


def _verdict(met) -> str:
    return "n/a" if met is None else ("met" if met else "MISSED")


def format_table(report: dict) -> str:
    """The benchmark as a plain-text table."""
    m, step, through, pareto = report["machine"], report["step_cost"], report["throughput"], report["pareto"]
    share, cost, pools = report["sharing"], report["evaluation_cost"], report["pools"]
    targets = report["targets"]
    us = lambda seconds: f"{seconds * 1e6:.3f} us"
    lines = [f"seatrig benchmark{' (quick mode)' if report['quick'] else ''}: {m['cores_usable']} usable cores "
             f"({m['cores_total']} total), {m['cpu']}; Python {m['python']}, MuJoCo {m['mujoco']}, numba {m['numba']}",
             f"load average (1, 5, 15 min) at start {m['load_average_1_5_15min']}, at end "
             f"{report['load_average_at_end_1_5_15min']} (other work on the machine slows every figure)",
             f"each figure the median of {step['repeats']} repetitions unless said; excitation "
             f"{report['excitation'].get('kind')} {step['steps'] - 1} steps of {step['timestep_s'] * 1e3:g} ms",
             "",
             f"{'figure':58s} {'value':>16s}   target",
             f"{'bare mj_step, one call mj_step(m, d, nstep=N), per step':58s} {us(step['bare_mj_step_nstep_s']):>16s}",
             f"{'bare mj_step, Python loop of mj_step(m, d), per step':58s} {us(step['bare_mj_step_python_loop_s']):>16s}",
             f"{'full simulation (simulate + TFE + travel), per step':58s} {us(step['full_simulation_s']):>16s}",
             f"{'  of which simulate(), per step':58s} {us(step['simulate_only_s']):>16s}",
             f"{'  of which criteria (TFE, travel), per step':58s} {us(step['criteria_per_step_s']):>16s}",
             f"{'ratio full / bare (' + ('nstep' if step['ratio_reference'] == 'nstep' else 'Python loop') + ', the faster)':58s} "
             f"{step['ratio']:>15.3f}x   <= {TARGET_STEP_RATIO:g}  {_verdict(targets['step_ratio_le_1.6']['met'])}",
             f"{'ratio full / bare Python loop':58s} {step['ratio_vs_python_loop']:>15.3f}x",
             f"{'real-time factor, one core (sim s / wall s)':58s} {step['real_time_factor']:>15.0f}x   >= "
             f"{TARGET_REAL_TIME_FACTOR:g}  {_verdict(targets['real_time_factor_ge_300']['met'])}",
             f"{'real-time factor of the bare loop':58s} {step['bare_real_time_factor']:>15.0f}x",
             f"{'evaluations/s, 1 worker process':58s} {through['one_worker_per_s']:>16.2f}",
             f"{'evaluations/s, ' + str(through['workers']) + ' worker processes':58s} {through['n_workers_per_s']:>16.2f}",
             f"{'  speedup (efficiency = speedup / N)':58s} {through['speedup']:>15.2f}x   >= "
             f"{TARGET_SCALING * through['workers']:.1f}x ({through['efficiency']:.2f})  "
             f"{_verdict(targets['scaling_ge_0.9N']['met'])}",
             f"{'  same pools, pure-CPU tasks (what the cores give)':58s} {through['machine_speedup_pure_cpu']:>15.2f}x   "
             f"(efficiency {through['machine_efficiency_pure_cpu']:.2f})",
             f"{'  evaluation':58s} {through['backend']}, {through['evaluations']} designs of "
             f"{through['excitation_s']:g} s",
             f"{'recorded (CSV) excitation, ' + format(share['excitation_s'], 'g') + ' s, ' + str(share['workers']) + ' workers:':58s}",
             f"{'  bytes pickled per task, arrays in every task':58s} {share['unshared_task_bytes']:>16,d}",
             f"{'  bytes pickled per task, sent once (executors.share)':58s} {share['shared_task_bytes']:>16,d}",
             f"{'  evaluations/s, arrays in every task / sent once':58s} "
             f"{share['unshared_per_s']:>7.2f} / {share['shared_per_s']:.2f}   "
             f"TFEs {'identical' if share['tfe_unshared'] == share['tfe_shared'] else 'DIFFER'}",
             f"{'one evaluation, criteria-only record (what candidates run)':58s} "
             f"{cost['criteria_only_s'] * 1e3:>13.1f} ms",
             f"{'one evaluation, full record (evaluate_design full=True)':58s} {cost['full_record_s'] * 1e3:>13.1f} ms",
             f"{'  saving of criteria-only vs full':58s} {cost['saving_vs_full'] * 100:>14.1f} %   "
             f"numbers {'identical' if cost['identical'] else 'DIFFER'}",
             f"{'evaluations/s, ' + str(pools['workers']) + ' local processes / ' + str(pools['workers']) + ' threads':58s} "
             f"{pools['processes_per_s']:>7.2f} / {pools['threads_per_s']:.2f}   "
             f"records {'identical' if pools['identical_records'] else 'DIFFER'}",
             f"{'  threads / processes':58s} {pools['threads_over_processes']:>15.2f}x",
             f"{'engine start-up to first result, processes / threads':58s} "
             f"{pools['processes_startup_s']:>7.2f} / {pools['threads_startup_s']:.2f} s   (of which the cold first "
             f"evaluation {pools['first_evaluation_s']:.2f} s; default pool: {pools['default_pool']})",
             (f"{'default seatrig pareto, whole command (median of 3 seeds)':58s} {pareto['wall_s']:>14.1f} s   "
              f"<= {TARGET_PARETO_S:g} s  {_verdict(targets['pareto_le_60s']['met'])}\n"
              f"{'  its evaluations (median)':58s} {pareto['evaluations']:>14.0f}     <= {TARGET_PARETO_EVALUATIONS}  "
              f"{_verdict(targets['pareto_evaluations_le_800']['met'])}")
             if pareto["wall_s"] is not None else
             f"{'default Pareto study, wall':58s} {pareto['status']}",
             "",
             f"{'excitation':>11s} {'samples':>9s} {'sim+criteria':>13s} {'per sim s':>11s} {'generate':>9s} "
             f"{'peak RSS':>9s} {'baseline':>9s} {'record':>8s}  (fresh process each, median of "
             f"{report['durations'][0]['repeats']})"]
    for row in report["durations"]:
        lines.append(f"{row['duration_s']:>9g} s {row['samples']:>9d} {row['simulate_and_criteria_s']:>11.3f} s "
                     f"{row['per_simulated_second_s'] * 1e3:>8.3f} ms {row['excitation_generation_s']:>7.3f} s "
                     f"{row['peak_rss_mb']:>6.0f} MB {row['baseline_rss_mb']:>6.0f} MB {row['record_mb']:>5.0f} MB")
    memory = targets["memory_1h_lt_2GB"]
    if memory["value"] is not None:
        lines.append(f"peak memory for 1 h at {1 / step['timestep_s']:g} Hz: {memory['value']:.0f} MB "
                     f"(target < {TARGET_MEMORY_1H_MB:g} MB)  {_verdict(memory['met'])}")
    return "\n".join(lines)
