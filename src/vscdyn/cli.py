"""Command line: thin wrappers over the Python API.

    vscdyn --version
    vscdyn pf CASE [--dyr FILE] [--json] [--no-branches]
    vscdyn sim CASE [--dyr FILE] --tf 20 [--dt 0.01] [--fault BUS,T_ON,T_OFF[,R,X]]
               [--trip-line NAME,T[,T_RECLOSE]] [--trip-gen NAME,T] [--step PATH,T,DELTA]
               [--vars PATTERN] [--degrees] [--format csv|parquet|npz] [--plot PATTERN]
               --out out.csv
    vscdyn eig CASE [--dyr FILE] [--json] [--electromechanical] [--plot FIG.png]
    vscdyn plot FILE.csv PATTERN... [--save FIG.png] [--degrees]
    vscdyn convert IN [--dyr FILE] -o OUT.toml
    vscdyn cct CASE --fault-bus B [--tol 1e-3] [--json]
    vscdyn paper [--out DIR] [--machines M] [--dt S] [--scenarios A,B] [--workers N] [--no-damping]
    vscdyn paper-analysis --out DIR [--machines M] [--workers N]
    vscdyn paper-readings --out DIR [--placements K,..] [--ends 9,6] [--e4 branch,base] ...
    vscdyn vsc-compare --out DIR
    vscdyn ibr-switched --out DIR [--controls gfl_ef,...] [--networks phasor,emt] [--f-sw HZ]
                        [--tf S]
    vscdyn sweep SPEC.toml --out DIR [--workers N | --scheduler ADDR]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from ._cli_errors import end_process, io_message, one_line_warnings, positive_int
from ._cli_options import events_of
from .errors import VscdynError

#: the integrators of vscdyn.sim.integrator.INTEGRATORS (not imported, to keep --help fast)
INTEGRATOR_NAMES = ("trbdf2", "be", "trbdf2-be")


def _case(args):
    from . import load_case

    return load_case(args.case, dyr=getattr(args, "dyr", None),
                     ignore_unsupported=getattr(args, "ignore_unsupported", False))


def _pipe_safe(func):
    """A command whose output may go to a pipe that closes early (``vscdyn eig kundur | head``)
    ends quietly: the rest of the output goes to /dev/null."""
    import functools
    import os

    @functools.wraps(func)
    def run(args) -> int:
        try:
            rc = func(args)
            sys.stdout.flush()
            return rc
        except BrokenPipeError:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 0

    return run


@_pipe_safe
def cmd_pf(args) -> int:
    from . import power_flow

    pf = power_flow(_case(args), q_limits=args.q_limits)
    if args.json:
        print(json.dumps(pf.to_dict(), indent=2))
    else:
        d = pf.to_dict()
        print(f"converged: {d['converged']} in {d['iterations']} iterations")
        print(f"{'bus':>10} {'v (pu)':>9} {'angle (deg)':>12}")
        for b in d["buses"]:
            print(f"{b['name']:>10} {b['v']:9.5f} {b['angle_deg']:12.4f}")
        print(f"{'generator':>10} {'P (MW)':>10} {'Q (Mvar)':>10}")
        for g in d["generators"]:
            print(f"{g['name']:>10} {g['p_mw']:10.3f} {g['q_mvar']:10.3f}")
        if args.branches:
            print("\n".join(pf.branch_table()))
        else:
            print(f"total losses: {pf.losses_mw:.3f} MW, {pf.losses_mvar:.3f} Mvar")
    return 0


def _progress(tf: float, label: str = "sim"):
    try:
        from tqdm import tqdm
    except ImportError:  # plain fallback
        state = {"next": 0.0}

        def cb(t: float) -> None:
            if t >= state["next"]:
                print(f"{label}: t = {t:.2f} / {tf:.2f} s", file=sys.stderr)
                state["next"] += max(tf / 10, 1e-9)

        return cb, lambda: None
    bar = tqdm(total=tf, desc=label, unit="s", bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s",
               file=sys.stderr, disable=None)

    def cb(t: float) -> None:
        bar.update(min(t, tf) - bar.n)  # tqdm throttles redrawing (mininterval)

    return cb, bar.close


def cmd_sim(args) -> int:
    import os
    import warnings

    from ._io import check_output_file
    from .sim import simulate
    from .validate import check_run

    cli_events = events_of(args)
    check_run(args.tf, args.dt, cli_events)  # before the case is read: a typo fails at once
    check_output_file(args.out)
    case = _case(args)
    # the events the case file holds (ANDES Toggle/Fault/Alter) that fall within the run, then
    # those of the command line
    held = list(case.options.get("events", []))
    inside = [e for e in held if max(e.times()) <= args.tf]
    if len(inside) < len(held):
        print(f"note: {len(held) - len(inside)} event(s) of the case file act after tf = "
              f"{args.tf:g} s and are left out", file=sys.stderr)
    events = inside + cli_events
    check_run(args.tf, args.dt, events)

    from .sim import LossOfSynchronism

    if args.format and os.path.splitext(args.out)[1].lstrip(".").lower() in ("csv", "parquet",
                                                                             "npz"):
        if os.path.splitext(args.out)[1].lstrip(".").lower() != args.format:
            raise VscdynError(f"--out {args.out} and --format {args.format} disagree")
    cb, close = _progress(args.tf) if not args.quiet else (None, lambda: None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LossOfSynchronism)  # reported below, on one line
            res = simulate(case, args.tf, events, dt=args.dt, integrator=args.integrator,
                           progress=cb)
    finally:
        close()
    written = res.save(args.out, args.format, vars=args.vars, degrees=args.degrees)
    n_series = len(res.select(*args.vars)) if args.vars else len(res.names)
    print(f"wrote {' and '.join(written)}: {len(res.t)} time points, {n_series} series "
          f"({res.stats.get('wall_s', 0):.2f} s)")
    if args.plot:
        from .plot import plot_results, style

        style.batch()
        png = os.path.splitext(args.out)[0] + ".png"
        fig = plot_results(res, *args.plot, degrees=args.degrees or None)
        style.save(fig, png)
        style.close(fig)
        print(f"wrote {png}")
    if res.status != "completed":
        print(f"warning: {res.message}", file=sys.stderr)
        return 3
    return 0


@_pipe_safe
def cmd_eig(args) -> int:
    from . import eigenanalysis

    er = eigenanalysis(_case(args))
    if args.json:
        print(json.dumps(er.to_dict(electromechanical=args.electromechanical), indent=2))
    else:
        print("\n".join(er.table(electromechanical=args.electromechanical)))
    if args.plot:
        from .plot import plot_splane, style

        style.batch()
        fig = plot_splane(er, electromechanical=args.electromechanical)
        style.save(fig, args.plot)
        style.close(fig)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def cmd_plot(args) -> int:
    import os

    from .plot import plot_results, style
    from .sim.results import read_results

    style.batch()
    src = read_results(args.file)
    degrees = True if args.degrees else (False if args.radians else None)
    fig = plot_results(src, *args.patterns, degrees=degrees, events=not args.no_events,
                       title=args.title)
    out = args.save or os.path.splitext(args.file)[0] + ".png"
    style.save(fig, out)
    style.close(fig)
    print(f"wrote {out}")
    return 0


def cmd_convert(args) -> int:
    from .case.toml_io import write_toml

    case = _case(args)
    if not args.output.lower().endswith(".toml"):
        raise VscdynError(f"-o {args.output}: vscdyn writes its own format, a .toml file")
    from ._version import __version__

    sources = [case.source or args.case] + ([args.dyr] if args.dyr else [])
    write_toml(case, args.output, header=f"converted by vscdyn {__version__} from "
               f"{' and '.join(str(x) for x in sources)}")
    print(f"wrote {args.output}: {len(case.buses)} buses, {len(case.branches)} branches, "
          f"{len(case.generators)} generators, {len(case.dynamics)} dynamic records")
    return 0


def cmd_cct(args) -> int:
    from .analysis.stability import bus_fault_cct

    r = bus_fault_cct(_case(args), args.fault_bus, tol=args.tol, t_max=args.t_max,
                      dt=args.dt)
    if args.json:
        print(json.dumps({"cct_s": r.cct_s, "bracket": list(r.bracket),
                          "evaluations": r.n_evals, "bus": args.fault_bus}))
    else:
        print(f"critical clearing time of a fault at bus {args.fault_bus}: {r.cct_s:.4f} s "
              f"(bracket {r.bracket[0]:.4f}-{r.bracket[1]:.4f} s, {r.n_evals} runs)")
    return 0


PAPER_DT_MAX = 0.02  # s


def cmd_paper(args) -> int:
    from ._io import output_dir
    from .studies.paper3m import run_paper
    from .validate import number

    scen = None
    if args.scenarios is not None:
        scen = [x.strip() for x in args.scenarios.split(",") if x.strip()]
        if not scen:
            raise VscdynError(f"--scenarios {args.scenarios!r} names no scenario; give e.g. "
                              "no_upfc,ef, or leave it out for all five")
    # the study's metrics (a swing's minimum, its settling) need a step well below the
    # swing's time scale; docs/paper3m.md checks 2.5-20 ms
    number("--dt", args.dt, lo=0.0, lo_open=True, hi=PAPER_DT_MAX)
    # written into a new folder that replaces --out whole at the end: an interrupted run
    # leaves the earlier report, CSVs and figures as they were, never a mix
    with output_dir(args.out) as out:
        run_paper(out, progress=not args.quiet, machines=args.machines, dt=args.dt,
                  scenarios=scen, workers=args.workers, check_dt=not args.no_dt_check,
                  damping=not args.no_damping, analysis=args.analysis)
    return 0


def cmd_vsc_compare(args) -> int:
    from .benches.compare import run_compare

    run_compare(args.out)
    return 0


def cmd_ibr_switched(args) -> int:
    from .benches.ibr_switched import CONTROLS, run_ibr_switched

    controls = [x.strip() for x in args.controls.split(",") if x.strip()] \
        if args.controls else None
    bad = [c for c in controls or [] if c not in CONTROLS]
    nets = tuple(x.strip() for x in args.networks.split(",") if x.strip())
    bad += [n for n in nets if n not in ("phasor", "emt")]
    if bad or not nets or not args.f_sw > 0 or not args.tf > 0.06:
        print(f"vscdyn ibr-switched: unknown control or network {bad}, or --f-sw <= 0, or "
              f"--tf <= 0.06 s (the events act at 0.05 s); controls: {', '.join(CONTROLS)}; "
              "networks: phasor, emt", file=sys.stderr)
        return 2
    run_ibr_switched(args.out, controls=controls, networks=nets, f_sw=args.f_sw, tf=args.tf,
                     progress=None if args.quiet else print)
    print(f"vscdyn ibr-switched: table in {args.out}/ibr_switched.md")
    return 0


def cmd_ibr_study(args) -> int:
    from .studies.ibr import run_study

    controls = tuple(x.strip() for x in args.controls.split(",") if x.strip()) \
        if args.controls else None
    run_study(args.out, controls=controls, workers=args.workers, progress=not args.quiet)
    print(f"vscdyn ibr-study: report in {args.out}/report.md")
    return 0


def cmd_sweep(args) -> int:
    from .analysis.sweep.cli import run_from_cli

    return run_from_cli(args.spec, args.out, workers=args.workers, scheduler=args.scheduler,
                        progress=not args.quiet)


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default unless it has none (None, False) or the help names it."""

    def _get_help_string(self, action):
        if action.default in (None, False) or "default" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


def build_parser() -> argparse.ArgumentParser:
    from ._version import __version__

    p = argparse.ArgumentParser(prog="vscdyn", description=__doc__.split("\n")[0])
    p.add_argument("--version", action="version", version=f"vscdyn {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    def case_args(sp):
        sp.add_argument("case", help="built-in case name or a .toml, .raw, .m, .xlsx or .json file")
        sp.add_argument("--dyr", help="PSS/E dynamic data file (with a .raw case)")
        sp.add_argument("--ignore-unsupported", action="store_true",
                        help="skip dynamic records of models vscdyn does not implement")

    sp = sub.add_parser("pf", help="power flow", formatter_class=_Help,
                        description="Newton-Raphson power flow: bus voltages (pu, deg), "
                        "generator outputs (MW, Mvar), branch flows and losses (MW, Mvar).")
    case_args(sp)
    sp.add_argument("--json", action="store_true", help="print the result as JSON")
    sp.add_argument("--q-limits", action="store_true", help="enforce generator Q limits")
    sp.add_argument("--no-branches", dest="branches", action="store_false",
                    help="leave out the branch-flow table (the total losses remain)")
    sp.set_defaults(func=cmd_pf)

    sp = sub.add_parser("sim", help="time-domain simulation", formatter_class=_Help,
                        description="Simulate from the power-flow equilibrium; write the series "
                        "(and a sidecar <stem>.json with units, case, events and settings).")
    case_args(sp)
    sp.add_argument("--tf", type=float, required=True, help="end time (s)")
    sp.add_argument("--dt", type=float, default=0.01, help="time step (s)")
    sp.add_argument("--integrator", choices=INTEGRATOR_NAMES, default="trbdf2",
                    help="integration method: trbdf2 (TR-BDF2), be (backward Euler), trbdf2-be "
                    "(TR-BDF2 with a backward-Euler step after each event: no overshoot of a "
                    "converter's fast currents at a fault)")
    sp.add_argument("--fault", action="append", metavar="BUS,T_ON,T_OFF[,R,X]",
                    help="three-phase fault at a bus from T_ON to T_OFF (s), through R + jX "
                    "(pu on the system base, default 0 + j1e-4); repeatable")
    sp.add_argument("--trip-line", action="append", metavar="NAME,T[,T_RECLOSE]",
                    help="branch NAME out of service at T (s), back at T_RECLOSE (s); "
                    "repeatable")
    sp.add_argument("--trip-gen", action="append", metavar="NAME,T",
                    help="generator NAME disconnected at T (s); repeatable")
    sp.add_argument("--step", action="append", metavar="PATH,T,DELTA",
                    help="device parameter PATH (<kind>.<name>.<parameter>, e.g. "
                    "exc.1_1.vref) changed by DELTA (its own unit) at T (s); PATH,T,=VALUE sets "
                    "it; repeatable")
    sp.add_argument("--out", required=True,
                    help="results file (.csv, .parquet or .npz); the sidecar <stem>.json is "
                    "written beside it")
    sp.add_argument("--format", choices=("csv", "parquet", "npz"), default=None,
                    help="file format (default: from the suffix of --out, else csv)")
    sp.add_argument("--vars", action="append", metavar="PATTERN",
                    help="write only the series matching this glob, e.g. 'gen.*.omega' "
                    "(repeatable; default: all output series)")
    sp.add_argument("--degrees", action="store_true",
                    help="write angles (delta, angle) in degrees instead of radians")
    sp.add_argument("--plot", action="append", metavar="PATTERN",
                    help="also plot the series matching this glob to <stem of --out>.png "
                    "(repeatable)")
    sp.add_argument("--max-steps", type=positive_int, default=None,
                    help="refuse runs of more than this many steps tf/dt (default 1000000)")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.set_defaults(func=cmd_sim)

    sp = sub.add_parser("eig", help="small-signal eigenvalues", formatter_class=_Help,
                        description="Linearise at the power-flow equilibrium: eigenvalues "
                        "(1/s, rad/s), frequency (Hz), damping ratio and the most participating "
                        "state. Zero modes (|lambda| < 0.01 1/s) are shown as such.")
    case_args(sp)
    sp.add_argument("--json", action="store_true", help="print the modes as JSON")
    sp.add_argument("--electromechanical", action="store_true",
                    help="only the oscillatory modes between 0.1 and 3 Hz")
    sp.add_argument("--plot", metavar="FIG.png", default=None,
                    help="also draw the s-plane with lines of constant damping to this file")
    sp.set_defaults(func=cmd_eig)

    sp = sub.add_parser("plot", help="plot series from a results file", formatter_class=_Help,
                        description="Plot series of a file written by 'vscdyn sim' (csv, parquet "
                        "or npz, with its sidecar for units and events).")
    sp.add_argument("file", help="results file (.csv, .parquet, .npz)")
    sp.add_argument("patterns", nargs="+", metavar="PATTERN",
                    help="glob patterns of series, e.g. 'gen.*.omega' 'bus.8.v'")
    sp.add_argument("--save", metavar="FIG.png", default=None,
                    help="figure file (default: <stem of FILE>.png; .pdf and .svg work too)")
    g = sp.add_mutually_exclusive_group()
    g.add_argument("--degrees", action="store_true", help="show angles in degrees")
    g.add_argument("--radians", action="store_true",
                   help="show angles in radians (default: as in the file)")
    sp.add_argument("--no-events", action="store_true", help="do not mark event times")
    sp.add_argument("--title", default=None, help="figure title (default: the patterns)")
    sp.set_defaults(func=cmd_plot)

    sp = sub.add_parser("convert", help="convert a case to vscdyn's TOML format",
                        formatter_class=_Help,
                        description="Read a case (PSS/E .raw with .dyr, MATPOWER .m, TOML or a "
                        "built-in name) and write it as a vscdyn .toml file.")
    case_args(sp)
    sp.add_argument("-o", "--output", required=True, metavar="OUT.toml",
                    help="the TOML file to write")
    sp.set_defaults(func=cmd_convert)

    sp = sub.add_parser("cct", help="critical clearing time of a bus fault")
    case_args(sp)
    sp.add_argument("--fault-bus", required=True)
    sp.add_argument("--tol", type=float, default=1e-3)
    sp.add_argument("--t-max", type=float, default=1.0)
    sp.add_argument("--dt", type=float, default=0.002)
    sp.add_argument("--json", action="store_true")
    sp.set_defaults(func=cmd_cct)

    sp = sub.add_parser("paper", help="reproduce the paper's 3-machine UPFC study")
    sp.add_argument("--out", default="paper_out", help="output folder (default ./paper_out)")
    sp.add_argument("--quiet", action="store_true")
    sp.add_argument("--no-damping", action="store_true",
                    help="skip the UPFC damping-control scenarios (ef_tef, ef_tef_series, "
                         "ef_pod, pi_tef) and their tuning, which run by default")
    sp.add_argument("--damping", action="store_true", help=argparse.SUPPRESS)  # the default
    sp.add_argument("--analysis", action="store_true",
                    help="also run the robustness study (damping vs r and gains, CCTs) and "
                         "append it to report.md (minutes)")
    sp.add_argument("--machines", choices=("classical", "detailed"), default=None,
                    help="machine models (default: detailed)")
    sp.add_argument("--dt", type=float, default=0.01, help="time step (s, default 0.01)")
    sp.add_argument("--scenarios", default=None, metavar="A,B,...",
                    help="a subset of no_upfc,ef,ef_base,r0,pi (default: all five)")
    sp.add_argument("--workers", type=positive_int, default=None,
                    help="processes (default: the number of cores)")
    sp.add_argument("--no-dt-check", action="store_true",
                    help="skip the half-step accuracy run of ef")
    sp.set_defaults(func=cmd_paper)

    from .studies.paper3m.commands import add_parsers as add_paper_parsers

    add_paper_parsers(sub, positive_int)

    sp = sub.add_parser("vsc-compare", help="energy-function vs PI control on the VSC benches")
    sp.add_argument("--out", required=True)
    sp.set_defaults(func=cmd_vsc_compare)

    sp = sub.add_parser("ibr-switched", help="averaged inverters against the switched abc "
                        "model with PWM: load step and phase jump")
    sp.add_argument("--out", required=True, help="output folder")
    sp.add_argument("--controls", default=None,
                    help="comma-separated subset of gfl_ef,gfl_pi,droop_ef,droop_pi,vsm_ef,"
                    "vsm_pi (default: all)")
    sp.add_argument("--networks", default="phasor,emt",
                    help="the switched model's network: phasor, emt or both (default)")
    sp.add_argument("--f-sw", type=float, default=5000.0,
                    help="carrier frequency (Hz) (default: 5000)")
    sp.add_argument("--tf", type=float, default=0.25,
                    help="end time of each run (s), the events at 0.05 s (default: 0.25)")
    sp.add_argument("--quiet", action="store_true", help="no progress lines")
    sp.set_defaults(func=cmd_ibr_switched)

    sp = sub.add_parser("ibr-study", help="grid-following and grid-forming inverters, PI or "
                        "energy-function inner loop: fault ride-through and weakest grid")
    sp.add_argument("--out", required=True, help="output folder")
    sp.add_argument("--controls", default=None,
                    help="comma-separated subset of gfl_pi,gfl_ef,droop_pi,droop_ef,vsm_pi,"
                    "vsm_ef (default: all)")
    sp.add_argument("--workers", type=int, default=None,
                    help="worker processes (default: one per core)")
    sp.add_argument("--quiet", action="store_true", help="no progress lines")
    sp.set_defaults(func=cmd_ibr_study)

    sp = sub.add_parser("sweep", help="parameter sweep from a TOML spec")
    sp.add_argument("spec")
    sp.add_argument("--out", required=True)
    g = sp.add_mutually_exclusive_group()
    g.add_argument("--workers", type=positive_int, default=None)
    g.add_argument("--scheduler", default=None, help="Dask scheduler address")
    sp.add_argument("--quiet", action="store_true")
    sp.set_defaults(func=cmd_sweep)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; every error is one line on stderr and exit code 2.

    Exit codes: 0 done, 2 bad input (file, option, data), 3 a simulation that did not
    complete, 130 Ctrl-C, 143 SIGTERM, 141 a closed output pipe (quietly). An unexpected
    internal error is one line and exit 1 (``VSCDYN_DEBUG=1`` shows the traceback).
    """
    import os

    from .errors import Terminated
    from .jobs import terminate_on_sigterm

    args = build_parser().parse_args(argv)
    cmd = args.command
    import warnings

    old_show = one_line_warnings(cmd)
    if cmd not in ("convert", "plot"):  # commands that simulate
        from .compile.kernels import note_if_missing

        note_if_missing()
    old_steps = os.environ.get("VSCDYN_MAX_STEPS")
    if getattr(args, "max_steps", None) is not None:
        os.environ["VSCDYN_MAX_STEPS"] = str(args.max_steps)  # seen by worker processes too
    try:
        with terminate_on_sigterm():
            return int(args.func(args) or 0)
    except VscdynError as exc:
        print(f"vscdyn {cmd}: error: {exc}", file=sys.stderr)
        return 2
    except Terminated as exc:
        print(f"vscdyn {cmd}: terminated", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print(f"vscdyn {cmd}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout has gone (e.g. `| head`): stop quietly, and keep Python's
        # final flush of stdout from failing again
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 141
    except UnicodeError as exc:
        print(f"vscdyn {cmd}: error: a file is not valid text ({exc}); save it as UTF-8",
              file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"vscdyn {cmd}: error: {io_message(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - never a traceback for a user
        if os.environ.get("VSCDYN_DEBUG"):
            raise
        print(f"vscdyn {cmd}: internal error: {type(exc).__name__}: {exc} (please report it; "
              "VSCDYN_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1
    finally:
        warnings.showwarning = old_show
        if old_steps is None:  # main() may be called in-process (tests, notebooks)
            os.environ.pop("VSCDYN_MAX_STEPS", None)
        else:
            os.environ["VSCDYN_MAX_STEPS"] = old_steps


def run() -> None:
    """The ``vscdyn`` program: :func:`main`, then :func:`._cli_errors.end_process`."""
    end_process(main())


if __name__ == "__main__":  # pragma: no cover
    run()
