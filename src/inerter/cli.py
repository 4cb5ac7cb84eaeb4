"""The ``inerter`` command line: a thin layer over the public API.

Bad input prints one line ``inerter: error: …`` naming the argument and the value, and
exits with status 2; nothing already written is touched (results are written
atomically).
"""
from __future__ import annotations

import contextlib
import math
import sys
from pathlib import Path

import click

from ._errors import InerterError
from .ride import QuarterCar, make_controller, run_ride
from .structures import MAX_STOREYS, ShearFrame
from .systems import MR_LAWS as _MR_LAWS
from .systems import IsolatorSetup, RigSetup, SAIModel, TrackSetup

__all__ = ["main", "cli"]


#: the commands that run the engine (and so compile it on a first run)
_SIMULATING = ("rig", "track", "isolate", "transmissibility", "structure", "ride", "sweep",
               "identify", "predict", "reproduce")
#: the file parameters that a command writes (every other path parameter is read)
_OUTPUTS = ("output", "plot", "summary", "timeseries", "report_path")


def _kernels_of(command: str, params: dict) -> tuple:
    """The engine kernels (:data:`inerter.engine._jit.KERNELS`) a command's run needs
    first: where one is not compiled yet, the command says so before it starts."""
    if command == "sweep":
        system = params.get("system_") or "rig"
        return {"rig": ("lanes",), "ride": ("exact-batch",)}.get(system, ("exact",))
    if command == "predict" or (command == "identify" and
                                str(params.get("model") or "eq7") != "eq7"):
        return ("models",)  # (the MR-damper models' loop only)
    return ("exact",)  # (the passive and the compiled-law runs' one kernel)


class _Command(click.Command):
    """A command whose writes are one transaction: its path parameters are checked before
    it runs (no output may be an input or another output, or an existing folder; a
    ``--plot`` must have an image suffix), and every file it writes is renamed into place
    only when the whole command succeeded (:func:`inerter.io.output_transaction`)."""

    def invoke(self, ctx):
        from .io import check_paths, output_transaction

        outputs, inputs, folders, figures = {}, {}, [], []
        for param in self.params:
            if not isinstance(param.type, click.Path) and param.name != "mr_fit":
                continue
            value = ctx.params.get(param.name)
            if value is None:
                continue
            label = param.opts[0] if isinstance(param, click.Option) else param.name.upper()
            if param.name == "mr_fit":  # FILE[:MODEL]
                value = str(value).rsplit(":", 1)[0] if ":" in str(value) and not \
                    Path(str(value)).exists() else value
            if param.name in _OUTPUTS:
                outputs[label] = value
                if isinstance(param.type, click.Path) and not param.type.file_okay:
                    folders.append(label)
                if param.name == "plot":
                    figures.append(label)
            else:
                inputs[label] = list(value) if isinstance(value, tuple) else value
        check_paths(outputs, inputs, folders=folders, figures=figures)
        progress = contextlib.nullcontext()
        if self.name in _SIMULATING and sys.stderr.isatty():  # (a person waits: say why)
            from .engine._jit import cache_is_warm
            from .engine.warmup import compile_progress

            kernels = _kernels_of(self.name, ctx.params)
            if not all(cache_is_warm(k) for k in kernels):
                what, took = (("the MR-damper models", "a few seconds") if kernels == ("models",)
                              else ("the simulation engine", "under a minute on a 2-core "
                                                             "machine"))
                click.echo(f"inerter: compiling {what} once ({took}); later runs start at "
                           "once.", err=True)
                progress = compile_progress(sys.stderr, "inerter: compiling")
        # a result written to standard output keeps it clean: the status line goes to stderr
        to_stdout = any(str(v) == "-" for v in outputs.values())
        quiet = contextlib.redirect_stdout(sys.stderr) if to_stdout else contextlib.nullcontext()
        with output_transaction(), quiet, progress:
            return super().invoke(ctx)


class _Group(click.Group):
    """A group whose usage errors are one line and exit 2."""

    command_class = _Command

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not (sys.argv[1:] if args is None else list(args)):  # bare `inerter`: its help
            with click.Context(self, info_name=prog_name or "inerter", **self.context_settings) as ctx:
                click.echo(self.get_help(ctx))
            sys.exit(0)
        try:
            return super().main(args=args, prog_name=prog_name or "inerter",
                                complete_var=complete_var, standalone_mode=False, **extra)
        except click.exceptions.Exit as exc:
            sys.exit(exc.exit_code)
        except click.exceptions.Abort:
            click.echo("inerter: aborted", err=True)
            sys.exit(130)
        except click.ClickException as exc:
            click.echo(f"inerter: error: {_one_line(exc.format_message())}", err=True)
            sys.exit(2)
        except (InerterError, OSError) as exc:  # (a programming error stays a traceback)
            click.echo(f"inerter: error: {_one_line(str(exc))}", err=True)
            sys.exit(2)


def _default(obj, *path):
    """A default of the API (a dataclass instance's field, ``path`` into nested ones, or a
    function's keyword default), so that the CLI keeps no second copy of it."""
    if callable(obj) and not path[1:] and not hasattr(obj, "__dataclass_fields__"):
        import inspect

        return inspect.signature(obj).parameters[path[0]].default
    for name in path:
        obj = getattr(obj, name)
    return obj


_RIG, _TRACK, _ISO, _SAI = RigSetup(), TrackSetup(), IsolatorSetup(), SAIModel()
_FRAME, _CAR = ShearFrame(), QuarterCar()


def _no_effect(when: str, *names: str) -> None:
    """Refuse options given on the command line that do nothing ``when`` (a phrase such as
    ``"with --device none"``): a user who set them expects them to act."""
    from click.core import ParameterSource

    ctx = click.get_current_context()
    given = [p.opts[0] for p in ctx.command.params if p.name in names
             and ctx.get_parameter_source(p.name) == ParameterSource.COMMANDLINE]
    if given:
        raise click.UsageError(f"{', '.join(given)} {'has' if len(given) == 1 else 'have'} "
                               f"no effect {when}.")


def _one_line(msg: str) -> str:
    return " ".join(str(msg).split())


def _finite(ctx, param, value):
    if value is not None and not math.isfinite(value):
        raise click.BadParameter(f"must be finite, got {value!r}.", param=param)
    return value


def _positive(ctx, param, value):
    _finite(ctx, param, value)
    if value is not None and value <= 0:
        raise click.BadParameter(f"must be positive, got {value!r}.", param=param)
    return value


def _nonneg(ctx, param, value):
    _finite(ctx, param, value)
    if value is not None and value < 0:
        raise click.BadParameter(f"must be >= 0, got {value!r}.", param=param)
    return value


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="inerter")
def cli():
    """Semi-active MR inerters: design, simulate, identify, control."""


@cli.command()
@click.option("--calibrate", type=click.Choice(["plateau", "ideal", "eq7"]), default=None,
              help="Set the effective area ratio so that, at full current, the Coulomb "
              "plateau f + F_MR (plateau: the prototype's own basis), the ideal model's rig "
              "peak (ideal) or eq. 7's rig peak with its ringing (eq7) is --target-force.")
@click.option("--target-force", type=float, default=4000.0, show_default=True,
              callback=_positive, help="The force [N] the calibration aims at (the paper's "
              "'about 0-4 kN').")
def design(calibrate, target_force):
    """Print the default prototype's design summary (derived b, c_vis, F_MR(I), …)."""
    from .device import PROTOTYPE

    if calibrate is None:
        click.echo(PROTOTYPE.summary_text())
        return
    from .systems import calibrate_device

    dev, info = calibrate_device(PROTOTYPE, calibrate, target_force=target_force)
    click.echo(dev.summary_text())
    click.echo(
        f"Calibration ({info['basis']}): {info['measure_N']:.0f} N at {info['current_A']:g} A "
        f"(1 Hz, 20 mm on the rig for ideal/eq7) with the effective area ratio "
        f"{info['effective_area_ratio_before']:.3f} -> {info['effective_area_ratio']:.4f}: "
        f"F_MR({info['current_A']:g} A) {info['field_force_before_N']:.0f} -> "
        f"{info['field_force_N']:.0f} N")


@cli.command()
@click.option("--amplitude", type=float, default=_RIG.amplitude, show_default=True, callback=_positive,
              help="Displacement amplitude of the driven end [m].")
@click.option("--frequency", type=float, default=_RIG.frequency, show_default=True, callback=_positive,
              help="Excitation frequency [Hz].")
@click.option("--current", type=float, default=None, callback=_nonneg,
              help="Coil current [A]: F_MR from the device chain (field part + viscous part). "
              "Default 0 A.")
@click.option("--mr-force", type=float, default=None, callback=_nonneg,
              help="Constant MR force magnitude F_MR [N] as in eq. 7 (no separate viscous part).")
@click.option("--friction", type=float, default=None, callback=_nonneg,
              help="Inherent friction f [N] (prototype: 310).")
@click.option("--inertance", type=float, default=None, callback=_nonneg,
              help="Inertance b [kg] (prototype: 600).")
@click.option("--screw-stiffness", type=float, default=None, callback=_positive,
              help="Ball-screw stiffness k_s [N/m] (prototype: 5.5e6).")
@click.option("--screw-damping", type=float, default=None, callback=_nonneg,
              help="Ball-screw damping c_s [N s/m] (prototype: 7000).")
@click.option("--model", type=click.Choice(["nonlinear", "ideal"]), default="nonlinear",
              show_default=True, help="Eq. 7 (with the screw) or eq. 6.")
@click.option("--duration", type=float, default=10.0, show_default=True, callback=_positive,
              help="Simulated time [s].")
@click.option("--dt-out", type=float, default=1e-3, show_default=True, callback=_positive,
              help="Output step [s].")
@click.option("--output", type=click.Path(dir_okay=False), required=True,
              help="CSV file to write.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Also draw force-time, force-displacement and force-velocity to this image.")
@click.option("--params", type=click.Path(dir_okay=False), default=None,
              help="Device parameters from a fit (inerter identify's fit.json): k_s, c_s, "
              "friction, b, and F_MR for a --current that was identified.")
@click.option("--mr-model", type=click.Choice(list(_MR_LAWS)), default="coulomb", show_default=True,
              help="Law of the MR force: coulomb (eq. 7, rigid stick) or one with a pre-yield "
              "compliance (dahl, lugre, bouc-wen).")
@click.option("--pre-sliding-stiffness", type=float, default=_SAI.pre_sliding_stiffness,
              show_default=True, callback=_positive,
              help="Pre-yield stiffness k_pre of the dahl/lugre/bouc-wen MR force [N/m].")
@click.option("--backlash", type=float, default=0.0, show_default=True, callback=_nonneg,
              help="Play g in the screw and fixtures [m] (nonlinear model): the screw engages "
              "beyond |x1 - x2| >= g/2.")
def rig(amplitude, frequency, current, mr_force, friction, inertance, screw_stiffness,
        screw_damping, model, duration, dt_out, output, plot, params, mr_model,
        pre_sliding_stiffness, backlash):
    """Simulate the paper's test rig: a sine on one end, the force at the fixed end.

    Writes a CSV with time_s, x1_m, x1_velocity_m_s, x1_acceleration_m_s2, force_N,
    mr_force_N, friction_force_N, inerter_force_N, x2_m (nonlinear model) and mode
    (+1/-1 slipping, 0 sticking of the inherent friction's Coulomb element).  With
    --mr-model other than coulomb or a --backlash the run takes the Runge-Kutta solver.
    """
    from dataclasses import replace

    from .device import PROTOTYPE
    from .io import save_figure, write_csv
    from .systems import RigSetup, SAIModel, run_rig

    if current is not None and mr_force is not None:
        raise click.UsageError("give either --current or --mr-force, not both.")
    if mr_model == "coulomb":
        _no_effect("with --mr-model coulomb (rigid stick)", "pre_sliding_stiffness")
    if model == "ideal":
        _no_effect("with --model ideal (no screw)", "screw_stiffness", "screw_damping")
    sai = SAIModel.from_device(PROTOTYPE, current=current or 0.0, model=model)
    if params is not None:
        from .identify import apply_params

        sai = apply_params(sai, params, current)
    if mr_force is not None:
        sai = replace(sai, mr_force=mr_force, viscous=0.0)
    over = {k: v for k, v in (("friction", friction), ("inertance", inertance),
                              ("screw_stiffness", screw_stiffness),
                              ("screw_damping", screw_damping)) if v is not None}
    if backlash > 0 and model != "nonlinear":
        raise click.BadParameter("a backlash needs --model nonlinear (it is in series with the "
                                 "screw).", param_hint="--backlash")
    sai = replace(sai, mr=mr_model, backlash=backlash, pre_sliding_stiffness=pre_sliding_stiffness,
                  **over)
    setup = RigSetup(amplitude=amplitude, frequency=frequency, sai=sai)
    res = run_rig(setup, duration=duration, dt=dt_out)
    frame = res.to_frame()
    if current is not None:
        frame["current_A"] = current
    write_csv(frame, output)
    msg = (f"wrote {output}: {len(res.time)} samples, peak force "
           f"{abs(res.force[res.steady()]).max():.1f} N over the last cycle, "
           f"{res.result.n_events} stick/slip events")
    if plot:
        from .plotting import rig_loops

        law = "" if mr_model == "coulomb" else f", MR {mr_model}"
        gap = f", gap {backlash * 1e3:g} mm" if backlash else ""
        fig, _ = rig_loops(res, cycles=2, title=f"rig: {amplitude * 1e3:g} mm, {frequency:g} Hz, "
                           f"f + F_MR = {sai.friction + sai.mr_force:.0f} N, {model}{law}{gap}")
        save_figure(fig, plot, dpi=110)
        msg += f"; plot {plot}"
    click.echo(msg)


@cli.command()
@click.option("--target-inertance", "target", default="3000", show_default=True,
              help="Target inertance b* [kg]: a number, or START:END for a linear ramp over the run.")
@click.option("--amplitude", type=float, default=_TRACK.amplitude, show_default=True, callback=_positive,
              help="Displacement amplitude of the driven end [m].")
@click.option("--frequency", type=float, default=_TRACK.frequency, show_default=True, callback=_positive,
              help="Excitation frequency [Hz].")
@click.option("--friction", type=float, default=_TRACK.sai.friction, show_default=True, callback=_nonneg,
              help="Inherent friction f [N].")
@click.option("--inertance", type=float, default=None, callback=_positive,
              help="The device's own inertance b [kg] (prototype: 600).")
@click.option("--compensator", type=click.Choice(["ideal", "dissipative", "active"]),
              is_flag=False, flag_value="ideal", default=None,
              help="Add the compensator (paper eq. 9, Fig. 10): ideal (bare --compensator; a "
              "force source, as the paper simulates), dissipative (a semi-active damper: it "
              "only absorbs power) or active (an actuator rated --compensator-force-max and "
              "--compensator-power-max).")
@click.option("--model", type=click.Choice(["nonlinear", "ideal"]), default="nonlinear",
              show_default=True, help="Eq. 7 (with the screw) or eq. 6.")
@click.option("--f-max", type=float, default=None, callback=_nonneg,
              help="Bound of the MR force [N] (default: the device chain's field force at "
              f"its max current, {_TRACK.f_max:.0f} N; the paper's is about 4000).")
@click.option("--compensator-force-max", "--compensator-max", "compensator_max", type=float,
              default=_TRACK.compensator_max, show_default=True, callback=_nonneg,
              help="Bound of the compensator force [N] (--compensator-max: its older name).")
@click.option("--compensator-power-max", type=float, default=None, callback=_positive,
              help="--compensator active: its power rating [W] (default unlimited).")
@click.option("--sample-rate", type=float, default=1.0 / _TRACK.sample_period, show_default=True, callback=_positive,
              help="Controller sample rate [Hz] (zero-order hold).")
@click.option("--current-drive", is_flag=True,
              help="Command a coil current (inverse device chain, coil lag) instead of the force.")
@click.option("--supply-voltage", type=float, default=None, callback=_positive,
              help="--current-drive: the current loop's supply [V] (default "
              f"{_TRACK.supply_voltage:g}); the coil rises at its own L/R while the voltage "
              "saturates.")
@click.option("--duration", type=float, default=10.0, show_default=True, callback=_positive,
              help="Simulated time [s].")
@click.option("--dt-out", type=float, default=1e-3, show_default=True, callback=_positive,
              help="Output step [s].")
@click.option("--output", type=click.Path(dir_okay=False), required=True, help="CSV to write.")
@click.option("--summary", type=click.Path(dir_okay=False), default=None,
              help="Per-cycle CSV: target, fitted inertance, reachable fraction, energies.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Image of b' against b*, the forces and the compensator power.")
@click.option("--params", type=click.Path(dir_okay=False), default=None,
              help="Device parameters from a fit (inerter identify's fit.json): k_s, c_s, friction, b.")
def track(target, amplitude, frequency, friction, inertance, compensator, model, f_max,
          compensator_max, compensator_power_max, sample_rate, current_drive, supply_voltage,
          duration, dt_out, output, summary, plot, params):
    """Equivalent-inertance control (paper Figs. 9-12): make the SAI act as an inerter b*.

    The CSV has time_s, target_inertance_kg, relative_acceleration_m_s2,
    relative_velocity_m_s, force_N (at the fixed end, compensator included), mr_force_N,
    compensator_force_N (F_com of eq. 9: F = F_b + F_MR + f - F_com) and
    equivalent_inertance_kg (F/Δa, empty where |Δa| < 5 % of its peak).
    """
    from dataclasses import replace

    from .controllers import Target
    from .device import PROTOTYPE
    from .io import save_figure, write_csv
    from .systems import SAIModel, TrackSetup, run_track

    if compensator != "active":
        _no_effect("without --compensator active (it is its power rating)",
                   "compensator_power_max")
    if not current_drive:
        _no_effect("without --current-drive (it is the coil driver's supply)", "supply_voltage")
    tgt = Target.parse(target, duration)
    sai = SAIModel(inertance=inertance if inertance is not None else PROTOTYPE.inertance,
                   friction=friction, mr_force=0.0, screw_stiffness=PROTOTYPE.screw_stiffness,
                   screw_damping=PROTOTYPE.screw_damping, model=model)
    if params is not None:
        from .identify import apply_params

        sai = replace(apply_params(sai, params, None), mr_force=0.0)
        if inertance is not None:
            sai = replace(sai, inertance=inertance)
    setup = TrackSetup(target=tgt, amplitude=amplitude, frequency=frequency, sai=sai,
                       compensator=compensator or False,
                       f_max=f_max,
                       compensator_max=compensator_max, sample_period=1.0 / sample_rate,
                       current_drive=current_drive,
                       compensator_power_max=compensator_power_max or math.inf,
                       supply_voltage=supply_voltage or _TRACK.supply_voltage)
    res = run_track(setup, duration=duration, dt=dt_out)
    write_csv(res.to_frame(), output, float_format="%.9g")
    cyc = res.summary()
    if summary:
        write_csv(cyc, summary)
    if plot:
        from .plotting import tracking_figure

        fig, _ = tracking_figure(res)
        save_figure(fig, plot, dpi=100)
    last = cyc.iloc[-1] if len(cyc) else None
    msg = f"wrote {output}"
    if last is not None:
        reach = last["reachable_fraction"]
        reach = f"{reach:.0%}" if math.isfinite(reach) else "n/a (no controller sample in it)"
        msg += (f": last cycle target {last['target_inertance_kg']:.0f} kg, fitted "
                f"{last['fitted_inertance_kg']:.0f} kg, reachable {reach}")
        if compensator:
            msg += (f", {compensator} compensator supplies "
                    f"{last['compensator_net_supplied_J']:.1f} J/cycle net, peak "
                    f"{last['compensator_peak_power_W']:.0f} W")
    click.echo(msg)


def _sdof_options(f):
    for opt in reversed([
        click.option("--mass", type=float, default=_ISO.mass, show_default=True, callback=_positive,
                     help="Payload mass m [kg]."),
        click.option("--stiffness", type=float, default=_ISO.stiffness, show_default=True,
                     callback=_nonneg, help="Spring stiffness k [N/m]."),
        click.option("--damping", type=float, default=_ISO.damping, show_default=True,
                     callback=_nonneg, help="Damper c [N s/m]."),
    ]):
        f = opt(f)
    return f


@cli.command()
@_sdof_options
@click.option("--amplitude", type=float, default=_ISO.amplitude, show_default=True, callback=_positive,
              help="Base displacement amplitude [m].")
@click.option("--frequency", type=float, default=_ISO.frequency, show_default=True, callback=_positive,
              help="Base excitation frequency [Hz].")
@click.option("--device", type=click.Choice(["none", "sai"]), default=_ISO.device, show_default=True,
              help="No device (conventional isolator) or the SAI between base and payload.")
@click.option("--inertance", type=float, default=_ISO.sai.inertance, show_default=True, callback=_positive,
              help="SAI inertance b [kg].")
@click.option("--friction", type=float, default=_ISO.sai.friction, show_default=True, callback=_nonneg,
              help="SAI inherent friction f [N].")
@click.option("--viscous", type=float, default=_ISO.sai.viscous, show_default=True,
              callback=_nonneg, help="SAI off-state viscous coefficient c_vis [N s/m] (the "
              "device chain's; the paper's eq. 10 leaves it out: --viscous 0).")
@click.option("--current", type=float, default=None, callback=_nonneg,
              help="Constant coil current [A] (MR force from the prototype's device chain).")
@click.option("--controller", type=click.Choice(["inertance"]), default=None,
              help="Semi-active control law: 'inertance' tracks --target-inertance.")
@click.option("--target-inertance", default=None,
              help="b* [kg] for --controller inertance (default: --inertance): B or START:END.")
@click.option("--compensator", is_flag=True, help="Add the compensator (needs --controller).")
@click.option("--model", type=click.Choice(["ideal", "nonlinear"]), default=_ISO.sai.model,
              show_default=True, help="Eq. 10 with the ideal SAI, or with the screw's compliance.")
@click.option("--duration", type=float, default=20.0, show_default=True, callback=_positive,
              help="Simulated time [s].")
@click.option("--dt-out", type=float, default=1e-3, show_default=True, callback=_positive,
              help="Output step [s].")
@click.option("--output", type=click.Path(dir_okay=False), required=True, help="CSV to write.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Image of the payload acceleration and the device force.")
@click.option("--params", type=click.Path(dir_okay=False), default=None,
              help="Device parameters from a fit (inerter identify's fit.json): k_s, c_s, friction, b, and F_MR for an identified --current.")
def isolate(mass, stiffness, damping, amplitude, frequency, device, inertance, friction, viscous,
            current,
            controller, target_inertance, compensator, model, duration, dt_out, output, plot,
            params):
    """The paper's SDOF isolator (eq. 10, Figs. 13-14) under a sinusoidal base motion.

    The CSV has time_s, base_displacement_m, payload_displacement_m,
    payload_velocity_m_s, payload_acceleration_m_s2 (absolute) and device_force_N.
    """
    from .controllers import Target
    from .device import PROTOTYPE
    from .io import save_figure, write_csv
    from .systems import IsolatorSetup, SAIModel, run_isolator

    if device == "none":
        _no_effect("with --device none (no SAI)", "inertance", "friction", "viscous", "current",
                   "controller", "target_inertance", "compensator", "model", "params")
    if current is not None and controller is not None:
        raise click.UsageError("give either --current or --controller, not both.")
    if compensator and controller is None:
        raise click.UsageError("--compensator needs --controller inertance.")
    if target_inertance is not None and controller is None:
        raise click.UsageError("--target-inertance needs --controller inertance.")
    mr = 0.0 if current is None else float(PROTOTYPE.field_force(_check_current(current)))
    sai = SAIModel(inertance=inertance, friction=friction, mr_force=mr, viscous=viscous,
                   screw_stiffness=PROTOTYPE.screw_stiffness,
                   screw_damping=PROTOTYPE.screw_damping, model=model)
    if params is not None:
        from .identify import apply_params

        sai = apply_params(sai, params, current)
    target = None
    if controller == "inertance":
        target = Target.parse(target_inertance if target_inertance is not None else str(inertance),
                              duration)
    setup = IsolatorSetup(mass=mass, stiffness=stiffness, damping=damping, amplitude=amplitude,
                          frequency=frequency, device=device, sai=sai, target=target,
                          compensator=compensator)
    res = run_isolator(setup, duration=duration, dt=dt_out)
    write_csv(res.to_frame(), output)
    if plot:
        from .plotting import isolator_figure

        fig, _ = isolator_figure({f"{device}": res})
        save_figure(fig, plot, dpi=100)
    click.echo(f"wrote {output}: steady payload acceleration amplitude "
               f"{res.steady_amplitude():.4g} m/s^2 ({res.result.n_events} stick/slip events)")


def _check_current(current):
    from .device import PROTOTYPE

    if current > PROTOTYPE.coil.max_current:
        raise click.BadParameter(f"must be <= {PROTOTYPE.coil.max_current} A, got {current!r}.",
                                 param_hint="'--current'")
    return current


@cli.command()
@_sdof_options
@click.option("--inertance", type=float, default=0.0, show_default=True, callback=_nonneg,
              help="Inertance b [kg] between base and payload (0: none).")
@click.option("--friction", type=float, default=0.0, show_default=True, callback=_nonneg,
              help="Coulomb friction f [N] of the device (removed in the linear curve).")
@click.option("--fmin", type=float, default=0.1, show_default=True, callback=_positive,
              help="Lowest frequency [Hz].")
@click.option("--fmax", type=float, default=20.0, show_default=True, callback=_positive,
              help="Highest frequency [Hz].")
@click.option("--points", type=int, default=500, show_default=True,
              help="Log-spaced frequencies.")
@click.option("--stepped-sine", is_flag=True,
              help="Also simulate a stepped sine with the friction in place (measured curve).")
@click.option("--stepped-points", type=int, default=25, show_default=True,
              help="Frequencies of the stepped sine (a subset of the grid).")
@click.option("--envelope", is_flag=True,
              help="Also the semi-active envelope: the SAI (the prototype's chain: b, f + "
              "F_MR(I), c_vis; --inertance/--friction override b and f) at each of "
              "--currents, and the best of them per frequency (RMS of the payload's "
              "acceleration over the base's, batched exact runs).")
@click.option("--currents", default="0:1:11", show_default=True,
              help="--envelope: coil currents [A] as START:END:COUNT or a comma list.")
@click.option("--envelope-points", type=int, default=60, show_default=True,
              help="--envelope: frequencies computed (spread over the rows).")
@click.option("--amplitude", type=float, default=0.05, show_default=True, callback=_positive,
              help="Base amplitude of the stepped sine [m].")
@click.option("--output", type=click.Path(dir_okay=False), required=True, help="CSV to write.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, help="Bode-style image.")
def transmissibility(mass, stiffness, damping, inertance, friction, fmin, fmax, points,
                     stepped_sine, stepped_points, envelope, currents, envelope_points,
                     amplitude, output, plot):
    """Absolute acceleration transmissibility payload/base of the SDOF isolator.

    Linear part: |(b s^2 + c s + k) / ((m + b) s^2 + c s + k)| from the network (friction
    removed).  The CSV has frequency_Hz, transmissibility, phase_deg, and with
    --stepped-sine stepped_sine_transmissibility and stepped_sine_phase_deg on the rows
    that were simulated.
    """
    import numpy as np
    import pandas as pd

    from .analysis import frequency_response, stepped_sine as _stepped
    from .io import save_figure, write_csv
    from .systems import IsolatorSetup, SAIModel, isolator_network

    if fmin >= fmax:
        raise click.BadParameter(f"--fmin ({fmin:g}) must be below --fmax ({fmax:g}).",
                                 param_hint="'--fmin'")
    if fmax > 1e6:
        raise click.BadParameter(f"must be at most 1e6 Hz (a mechanical network), got {fmax:g}.",
                                 param_hint="'--fmax'")
    if points < 2:
        raise click.BadParameter(f"must be >= 2, got {points}.", param_hint="'--points'")
    if not stepped_sine:
        _no_effect("without --stepped-sine", "stepped_points")
    if not envelope:
        _no_effect("without --envelope", "currents", "envelope_points")
    if stepped_points < 1:
        raise click.BadParameter(f"must be >= 1, got {stepped_points}.",
                                 param_hint="'--stepped-points'")
    from ._limits import check_memory

    check_memory(8.0 * 12 * points, f"--points {points}", "ask for fewer frequencies")
    dev = "sai" if inertance > 0 or friction > 0 else "none"
    if dev == "sai" and inertance == 0:
        raise click.UsageError("a friction-only device needs --inertance > 0 for this model.")

    def net_at(f):
        sai = SAIModel(inertance=inertance or 1.0, friction=friction, model="ideal")
        return isolator_network(IsolatorSetup(mass=mass, stiffness=stiffness, damping=damping,
                                              amplitude=amplitude, frequency=f, device=dev,
                                              sai=sai))

    freq = np.geomspace(fmin, fmax, points)
    H = frequency_response(net_at(1.0), freq, output="payload")
    df = pd.DataFrame({"frequency_Hz": freq, "transmissibility": np.abs(H),
                       "phase_deg": np.degrees(np.angle(H))})
    if stepped_sine:
        idx = np.unique(np.round(np.linspace(0, points - 1, min(stepped_points, points))).astype(int))
        from rich.progress import Progress

        with Progress(transient=True) as prog:
            task = prog.add_task("stepped sine", total=idx.size)
            Hs = _stepped(net_at, freq[idx], output="payload", input="base",
                          progress=lambda k: prog.update(task, completed=k))
        col = np.full(points, np.nan)
        ph = np.full(points, np.nan)
        col[idx] = np.abs(Hs)
        ph[idx] = np.degrees(np.angle(Hs))
        df["stepped_sine_transmissibility"] = col
        df["stepped_sine_phase_deg"] = ph
    env_msg = ""
    if envelope:
        from .analysis import semi_active_envelope

        cur = _parse_currents(currents)
        if envelope_points < 1:
            raise click.BadParameter(f"must be >= 1, got {envelope_points}.",
                                     param_hint="'--envelope-points'")
        idx = np.unique(np.round(np.linspace(0, points - 1, min(envelope_points, points)))
                        .astype(int))
        env = semi_active_envelope(freq[idx], cur, mass=mass, stiffness=stiffness,
                                   damping=damping, amplitude=amplitude,
                                   friction=friction or None, inertance=inertance or None)
        for name, vals in (("conventional_transmissibility", env["conventional"]),
                           ("envelope_transmissibility", env["envelope"]),
                           ("envelope_current_A", env["envelope_current_A"])):
            col = np.full(points, np.nan)
            col[idx] = vals
            df[name] = col
        for j, c in enumerate(cur):
            col = np.full(points, np.nan)
            col[idx] = env["rms"][:, j]
            df[f"rms_transmissibility_{c:g}A"] = col
        from .analysis import helps_bands

        bands = helps_bands(env["frequency_Hz"], env["helps"])
        env_msg = ("; the SAI helps at " + (", ".join(f"{lo:.2f}-{hi:.2f} Hz" for lo, hi in bands)
                                           if bands else "no frequency computed")
                   + f" (envelope at least {env['envelope'].min():.3f})")
    write_csv(df, output)
    if plot:
        from .plotting import transmissibility_figure

        fig, _ = transmissibility_figure(df)
        save_figure(fig, plot, dpi=100)
    k = int(np.argmax(df["transmissibility"]))
    click.echo(f"wrote {output}: peak transmissibility {df['transmissibility'][k]:.3f} at "
               f"{df['frequency_Hz'][k]:.3f} Hz{env_msg}")


def _parse_currents(text: str):
    """``START:END:COUNT`` or a comma list of currents [A]."""
    import numpy as np

    try:
        if ":" in text:
            a, b, n = text.split(":")
            vals = np.linspace(float(a), float(b), int(n))
        else:
            vals = np.array([float(v) for v in text.split(",") if v.strip()])
    except ValueError:
        raise click.BadParameter(f"{text!r} is not START:END:COUNT or a comma list of "
                                 "numbers.", param_hint="'--currents'") from None
    if vals.size < 1 or not np.all(np.isfinite(vals)):
        raise click.BadParameter(f"{text!r} gives no finite currents.", param_hint="'--currents'")
    return vals


@cli.command()
@click.option("--storeys", type=click.IntRange(1, MAX_STOREYS), default=len(_FRAME.masses),
              show_default=True, help=f"Number of storeys (1-{MAX_STOREYS}).")
@click.option("--mass", type=float, default=_FRAME.masses[0], show_default=True, callback=_positive,
              help="Floor mass [kg] (every floor).")
@click.option("--stiffness", type=float, default=_FRAME.stiffnesses[0], show_default=True, callback=_positive,
              help="Storey stiffness [N/m] (every storey).")
@click.option("--damping-ratio", type=float, default=_FRAME.damping_ratio, show_default=True, callback=_nonneg,
              help="Rayleigh damping ratio of the first two modes.")
@click.option("--device", type=click.Choice(["none", "sai", "tid", "mr"]), default="sai",
              show_default=True, help="SAI, tuned inerter damper, MR damper (a hysteretic "
              "model, --mr-fit), or none.")
@click.option("--storey", type=int, default=_FRAME.device_storey, show_default=True,
              help="Storey of the device (1 = between ground and first floor).")
@click.option("--inertance", type=float, default=_FRAME.sai.inertance, show_default=True, callback=_positive,
              help="Device inertance b [kg].")
@click.option("--bound", "--friction", "friction", type=float, default=_FRAME.sai.friction,
              show_default=True, callback=_nonneg,
              help="SAI Coulomb bound f + F_MR [N] (--friction: its older name).")
@click.option("--tid-stiffness", type=float, default=_FRAME.tid[1], show_default=True, callback=_positive,
              help="TID spring [N/m] (in series with the inerter).")
@click.option("--tid-damping", type=float, default=_FRAME.tid[2], show_default=True, callback=_nonneg,
              help="TID damper [N s/m].")
@click.option("--mr-fit", type=click.Path(dir_okay=False), default=None,
              help="--device mr: the damper's model from `inerter identify --model ...` "
              "(FITS.json, its best model, or FITS.json:MODEL); default Spencer et al.'s "
              "(1997) values.")
@click.option("--mr-voltage", type=float, default=0.0, show_default=True, callback=_nonneg,
              help="--device mr: the constant command voltage [V] (passive), or the maximum "
              "under --controller clipped-optimal.")
@click.option("--controller", type=click.Choice(["passive", "clipped-optimal"]),
              default="passive", show_default=True,
              help="--device mr: a constant voltage, or Dyke et al.'s (1996) clipped-optimal "
              "law on an LQR desired force (--force-weight).")
@click.option("--force-weight", type=float, default=1e-11, show_default=True, callback=_positive,
              help="LQR weight of the desired force [1/N^2] against the drifts' [1/m^2].")
@click.option("--record", type=click.Path(dir_okay=False), default=None,
              help="Ground acceleration: two columns (time s, acceleration) or a PEER .AT2 "
              "file; `elcentro` for the shipped 1940 El Centro NS record.")
@click.option("--time-scale", type=float, default=1.0, show_default=True, callback=_positive,
              help="Multiply the record's time (0.2 for a 1:5 scale model).")
@click.option("--units", type=click.Choice(["m/s2", "g"]), default="m/s2", show_default=True,
              help="Acceleration units of a two-column --record.")
@click.option("--pga", type=float, default=3.0, show_default=True, callback=_positive,
              help="Peak ground acceleration of the synthetic Kanai-Tajimi motion [m/s^2].")
@click.option("--duration", type=float, default=20.0, show_default=True, callback=_positive,
              help="Length of the synthetic motion [s].")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True, help="Seed of the synthetic motion.")
@click.option("--output", type=click.Path(dir_okay=False), required=True,
              help="JSON with peak and RMS drifts and floor accelerations, vs the bare frame.")
@click.option("--timeseries", type=click.Path(dir_okay=False), default=None,
              help="CSV of drifts and absolute floor accelerations.")
def structure(storeys, mass, stiffness, damping_ratio, device, storey, inertance, friction,
              tid_stiffness, tid_damping, mr_fit, mr_voltage, controller, force_weight, record,
              time_scale, units, pga, duration, seed, output, timeseries):
    """A shear frame with an SAI, a tuned inerter damper or an MR damper under ground
    motion."""
    from dataclasses import replace

    from .io import dumps_json, write_csv, write_text
    from .structures import (GroundMotion, ShearFrame, el_centro, kanai_tajimi,
                             read_ground_motion, run_frame)
    from .systems import SAIModel

    if device != "mr" and (mr_fit or mr_voltage or controller != "passive"):
        raise click.UsageError("--mr-fit, --mr-voltage and --controller are for --device mr.")
    if record is None:  # (before minutes of synthesis: will its run fit in memory?)
        from .structures import check_frame_work

        check_frame_work(ShearFrame(masses=(mass,) * storeys, stiffnesses=(stiffness,) * storeys,
                                    damping_ratio=damping_ratio, device="none"), duration)
    if record == "elcentro":
        motion = el_centro(time_scale)
    else:
        motion = read_ground_motion(record, units=units) if record else kanai_tajimi(
            duration=duration, pga=pga, seed=seed)
        if time_scale != 1.0:
            motion = GroundMotion(motion.time * time_scale, motion.acceleration,
                                  name=f"{motion.name} (time x {time_scale:g})")
    kw = dict(masses=(mass,) * storeys, stiffnesses=(stiffness,) * storeys,
              damping_ratio=damping_ratio, device_storey=storey)
    frame = ShearFrame(device=device, sai=SAIModel(inertance=inertance, friction=friction,
                                                   model="ideal"),
                       tid=(inertance, tid_stiffness, tid_damping), **kw)
    ctl = None
    if device == "mr":
        frame = replace(frame, **_mr_damper(mr_fit), mr_command=0.0 if controller != "passive"
                        else mr_voltage)
        if controller == "clipped-optimal":
            ctl = _clipped_voltage(frame, mr_voltage or 2.25, force_weight)
    bare = run_frame(ShearFrame(device="none", **kw), motion)
    res = run_frame(frame, motion, controller=ctl)
    sb, sd = bare.summary(), res.summary()
    out = {"device": device, "storey": storey, "ground_motion": motion.name,
           "pga_m_s2": motion.pga, "controlled": sd, "uncontrolled": sb,
           "ratio": {k: [a / b if b else None for a, b in zip(sd[k], sb[k])]
                     for k in sd if isinstance(sd[k], list)}}
    if device == "mr":
        out["mr_damper"] = {"model": frame.mr_model, "parameters": dict(frame.mr_params),
                            "controller": controller, "voltage_V": mr_voltage or (
                                2.25 if controller != "passive" else 0.0)}
    write_text(dumps_json(out, "the frame's metrics"), output)
    if timeseries:
        write_csv(res.to_frame(), timeseries)
    click.echo(f"wrote {output}: peak drift storey {storey} "
               f"{sd['peak_drift_m'][storey - 1] * 1e3:.2f} mm vs {sb['peak_drift_m'][storey - 1] * 1e3:.2f} mm "
               f"uncontrolled; peak roof acceleration {sd['peak_floor_acceleration_m_s2'][-1]:.2f} vs "
               f"{sb['peak_floor_acceleration_m_s2'][-1]:.2f} m/s^2")


def _mr_damper(path) -> dict:
    """``mr_model`` and ``mr_params`` of a frame's MR damper: from a fit file
    (``FITS.json`` its best model, ``FITS.json:MODEL`` that one) or Spencer et al.'s."""
    from .mrmodels import MODELS, load_fits

    if path is None:
        return {"mr_model": "spencer",
                "mr_params": dict(zip(MODELS["spencer"].params, MODELS["spencer"].start))}
    from pathlib import Path

    file, model = str(path), ""
    if not Path(file).exists() and ":" in file:
        file, _, model = file.rpartition(":")
    loaded = load_fits(file)
    fits = loaded["fits"]
    model = model or loaded["best"]
    if model not in fits:
        raise click.BadParameter(f"{file} has no fit of {model!r} (it has {', '.join(fits)}).",
                                 param_hint="'--mr-fit'")
    if model == "bingham":
        raise click.BadParameter("bingham has no state to put in a network; fit dahl, lugre, "
                                 "bouc-wen or spencer.", param_hint="'--mr-fit'")
    return {"mr_model": model, "mr_params": dict(fits[model].values)}


def _clipped_voltage(frame, v_max: float, force_weight: float):
    """Dyke et al.'s clipped-optimal voltage law on the frame's LQR desired force."""
    from .controllers import ClippedVoltage
    from .structures import _floor, frame_lqr_gain

    gain = frame_lqr_gain(frame, force_weight=force_weight)
    states = tuple((_floor(i), q) for q in ("x", "v") for i in range(1, frame.n + 1))
    return ClippedVoltage("mr", gain, states, v_max, 1e-3)


@cli.command()
@click.option("--class", "--road-class", "road_class", default=_default(run_ride, "road_class"),
              show_default=True, help="ISO 8608 road class A-H (--road-class as in `inerter ride`).")
@click.option("--speed", type=float, default=20.0, show_default=True, callback=_positive,
              help="Vehicle speed [m/s].")
@click.option("--duration", type=float, default=60.0, show_default=True, callback=_positive,
              help="Length of the time signal [s].")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True, help="Random seed.")
@click.option("--dt", "--dt-out", "dt", type=float, default=1e-3, show_default=True,
              callback=_positive, help="Sampling interval [s] (--dt-out as elsewhere).")
@click.option("--contact-length", type=float, default=None, callback=_positive,
              help="Tyre contact length [m] for the enveloping low pass (off by default).")
@click.option("--output", type=click.Path(dir_okay=False), required=True,
              help="CSV with time_s, road_m (and distance_m).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Profile and its spatial PSD against the class level.")
def road(road_class, speed, duration, seed, dt, contact_length, output, plot):
    """An ISO 8608 random road profile as a time signal at a vehicle speed."""
    import numpy as np
    import pandas as pd

    from .excitation import check_road_rate, iso8608_road
    from .io import save_figure, write_csv

    check_road_rate(speed, dt)
    prof = iso8608_road(road_class, length=max(1000.0, speed * duration), seed=seed,
                        contact_length=contact_length)
    t, z = prof.time_series(speed, duration, dt)
    write_csv(pd.DataFrame({"time_s": t, "road_m": z, "distance_m": speed * t}), output)
    if plot:
        from .plotting import road_figure

        fig, _ = road_figure(prof, speed * t, z)
        save_figure(fig, plot, dpi=100)
    click.echo(f"wrote {output}: class {prof.road_class}, {t.size} samples, RMS height "
               f"{np.sqrt(np.mean((z - z.mean()) ** 2)) * 1e3:.2f} mm")


@cli.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--column", required=True, help="Acceleration column [m/s^2].")
@click.option("--time-column", default="time_s", show_default=True, help="Time column [s].")
@click.option("--weighting", type=click.Choice(["Wk", "Wd"]), default="Wk", show_default=True,
              help="ISO 2631-1 weighting: Wk vertical, Wd horizontal.")
@click.option("--output", type=click.Path(dir_okay=False), default=None,
              help="JSON to write (else printed).")
def comfort(file, column, time_column, weighting, output):
    """ISO 2631-1 comfort of an acceleration record: weighted RMS, VDV, crest factor."""
    from .comfort import comfort_of_csv
    from .io import dumps_json, write_text

    res = comfort_of_csv(file, column, time_column, weighting)
    text = dumps_json(res, f"the comfort measures of {file}")
    if output:
        write_text(text, output)
        click.echo(f"wrote {output}: weighted RMS {res['weighted_rms_m_s2']:.3f} m/s^2, "
                   f"{res['comfort']}")
    else:
        click.echo(text)


@cli.command()
@click.option("--controller", type=click.Choice(["none", "passive", "skyhook", "skyhook-onoff",
                                                 "groundhook", "hybrid", "clipped-optimal",
                                                 "inertance"]),
              default="passive", show_default=True,
              help="Semi-active law; 'passive' is the SAI at 0 A, 'none' a conventional damper.")
@click.option("--road-class", "--class", "road_class", default=_default(run_ride, "road_class"),
              show_default=True, help="ISO 8608 class A-H (--class as in `inerter road`).")
@click.option("--speed", type=float, default=_default(run_ride, "speed"), show_default=True, callback=_positive,
              help="Vehicle speed [m/s].")
@click.option("--duration", type=float, default=_default(run_ride, "duration"), show_default=True, callback=_positive,
              help="Simulated time [s].")
@click.option("--seed", type=click.IntRange(min=0), default=_default(run_ride, "seed"), show_default=True, help="Road seed.")
@click.option("--model", type=click.Choice(["ideal", "nonlinear"]), default="ideal",
              show_default=True, help="SAI model (nonlinear: with a car-scale screw compliance).")
@click.option("--c-sky", type=float, default=_default(make_controller, "c_sky"),
              show_default=True, callback=_nonneg,
              help="Skyhook (and hybrid) gain [N s/m].")
@click.option("--c-ground", type=float, default=_default(make_controller, "c_ground"),
              show_default=True, callback=_nonneg,
              help="Groundhook (and hybrid) gain [N s/m].")
@click.option("--alpha", type=click.FloatRange(0.0, 1.0),
              default=_default(make_controller, "alpha"), show_default=True,
              help="Hybrid blend: alpha skyhook + (1 - alpha) groundhook.")
@click.option("--target-inertance", type=float,
              default=_default(make_controller, "target_inertance"), show_default=True,
              callback=_nonneg, help="--controller inertance: the target b* [kg].")
@click.option("--current-drive", is_flag=True, help="Command a coil current (prototype coil lag).")
@click.option("--output", type=click.Path(dir_okay=False), required=True, help="JSON of metrics.")
@click.option("--timeseries", type=click.Path(dir_okay=False), default=None, help="CSV time series.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, help="Image of the run.")
def ride(controller, road_class, speed, duration, seed, model, c_sky, c_ground, alpha,
         target_inertance, current_drive, output, timeseries, plot):
    """Quarter car with the SAI on an ISO 8608 road: comfort, travel, tyre load, MR power."""
    from .io import dumps_json, save_figure, write_csv, write_text
    from .ride import QuarterCar, run_ride

    if controller in ("none", "passive"):
        _no_effect(f"with --controller {controller} (no control law sets a current)",
                   "current_drive")
    if controller == "none":
        _no_effect("with --controller none (a conventional damper, no SAI)", "model")
    car = QuarterCar().with_model(model)
    drive = car.coil_drive() if current_drive else None
    res = run_ride(car, controller=controller, road_class=road_class, speed=speed,
                   duration=duration, seed=seed, drive=drive, c_sky=c_sky, c_ground=c_ground,
                   alpha=alpha, target_inertance=target_inertance)
    m = res.metrics()
    m.update(road_class=road_class.upper(), speed_m_s=speed, duration_s=duration, seed=seed)
    from .ride import LAW_GAINS
    from .sweep_systems import system

    given = {"c_sky": c_sky, "c_ground": c_ground, "alpha": alpha,
             "target_inertance": target_inertance}
    columns = system("ride").options  # (the law's gains, named as in sweep rows)
    m.update({columns[k].column: given[k] for k in LAW_GAINS.get(controller, ())})
    write_text(dumps_json(m, "the ride's metrics"), output)
    if timeseries:
        write_csv(res.to_frame(), timeseries)
    if plot:
        from .plotting import ride_figure

        fig, _ = ride_figure(res)
        save_figure(fig, plot, dpi=100)
    click.echo(f"wrote {output}: weighted body acceleration "
               f"{m['weighted_body_acceleration_rms_m_s2']:.3f} m/s^2 ({m['comfort']}), travel "
               f"{m['suspension_travel_rms_m'] * 1e3:.2f} mm RMS, tyre load "
               f"{m['dynamic_tyre_load_rms_N']:.0f} N RMS")


_SWEEP_FLAGS = [  # (flag, help): every system's options; which system has which: sweep_systems
    ("--amplitude", "rig, isolate, track: amplitude [m]"),
    ("--frequency", "rig, isolate, track: frequency [Hz]"),
    ("--mr-force", "rig: MR force [N]"), ("--friction", "rig, isolate, track: friction [N]"),
    ("--current", "rig, isolate: current [A] (device chain)"),
    ("--inertance", "rig, isolate, track, structure: inertance [kg]"),
    ("--screw-stiffness", "rig: k_s [N/m]"), ("--screw-damping", "rig: c_s [N s/m]"),
    ("--controller", ("ride: passive, skyhook, skyhook-onoff, groundhook, hybrid, "
                      "clipped-optimal, inertance or none; isolate: none or inertance")),
    ("--road-class", "ride: ISO 8608 class A-H"), ("--speed", "ride: speed [m/s]"),
    ("--c-sky", "ride: skyhook gain [N s/m]"), ("--c-ground", "ride: groundhook gain [N s/m]"),
    ("--alpha", "ride: hybrid blend (0-1)"),
    ("--target-inertance", "ride, isolate, track: the inertance law's target [kg]"),
    ("--compensator", "isolate: no or yes; track: none, ideal, dissipative or active"),
    ("--f-max", "track: MR force bound [N]"),
    ("--compensator-max", "track: compensator force bound [N]"),
    ("--sample-rate", "track: controller sample rate [Hz]"),
    ("--storeys", "structure: number of storeys (fixed)"),
    ("--storey", "structure: the device's storey (fixed)"),
    ("--device", "structure: none, sai or tid; isolate: none or sai"),
    ("--mass", "structure: floor mass; isolate: payload [kg]"),
    ("--stiffness", "structure: storey; isolate: spring [N/m]"),
    ("--damping", "isolate: damper [N s/m]"),
    ("--viscous", "isolate: SAI off-state viscous coefficient [N s/m]"),
    ("--damping-ratio", "structure: Rayleigh damping ratio"),
    ("--bound", "structure: SAI Coulomb bound [N]"),
    ("--tid-stiffness", "structure: TID spring [N/m]"),
    ("--tid-damping", "structure: TID damper [N s/m]"),
    ("--pga", "structure: peak ground acceleration of the Kanai-Tajimi motion [m/s^2]"),
    ("--units", "structure: acceleration units of two-column --records, m/s2 or g"),
]
def _expand_records(values) -> list:
    """``--records`` values: files, or patterns (``*``, ``?``, ``[``) expanded in order."""
    import glob

    out = []
    for v in [values] if isinstance(values, str) else list(values):
        v = str(v)
        if any(c in v for c in "*?["):
            hits = sorted(glob.glob(v))
            if not hits:
                raise click.BadParameter(f"{v!r} matches no file.", param_hint="'--records'")
            out += hits
        else:
            out.append(v)
    return out


_SWEEP_CHOICES = ("--controller", "--road-class", "--storeys", "--storey", "--device",
                  "--compensator", "--units")


def _sweep_options(f):
    for flag, text in reversed(_SWEEP_FLAGS):
        f = click.option(flag, flag[2:].replace("-", "_"), default=None,
                         help=text + ("." if flag in _SWEEP_CHOICES else ": V or LO:HI."))(f)
    return f


@cli.command()
@click.option("--system", "system_", default=None,
              help="What to sweep: rig (default), isolate, track, ride or structure.")
@_sweep_options
@click.option("--seeds", default=None,
              help="ride, structure: seeds A:B (inclusive) of the random excitation; every "
              "sample runs once per seed.")
@click.option("--records", multiple=True,
              help="structure: ground-motion files instead of --seeds (two columns or PEER "
              ".AT2; a quoted pattern such as 'quakes/*.AT2', or the option repeated); every "
              "sample runs once under each record, for the record's length.")
@click.option("--model", default=None, help="rig: nonlinear (default) or ideal; ride: ideal "
              "(default) or nonlinear.")
@click.option("--samples", type=int, default=None,
              help="Number of design samples (default 1000 with a range, else 1).")
@click.option("--duration", type=float, default=None,
              help="Simulated time per run [s] (default: rig 10, ride 60, structure 20).")
@click.option("--seed", type=click.IntRange(min=0), default=None, help="Seed of the design (default 1).")
@click.option("--design", type=click.Choice(["random", "lhs", "sobol", "grid"]), default=None,
              help="Design of experiments (default random).")
@click.option("--chunk-size", type=int, default=None,
              help="Runs per task (default: rig 10000, ride and structure 64).")
@click.option("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT.")
@click.option("--config", type=click.Path(dir_okay=False), default=None,
              help="TOML file with a [sweep] table saying the same as the flags.")
@click.option("--output", type=click.Path(dir_okay=False), default=None,
              help="sweep.csv or sweep.nc (netCDF with parameters as coordinates).")
def sweep(config, output, scheduler, system_, records, **flags):
    """Sweep or Monte-Carlo a system: the rig (default), the isolator, inertance
    tracking, the quarter car or the frame.

    Rig rows: the sampled parameters (amplitude_m, frequency_Hz, mr_force_N, ...) and
    peak_force_N, rms_force_N, dissipated_energy_J, equivalent_inertance_kg, status,
    over the last full cycle of every run.  Ride rows (--system ride --seeds 1:200):
    seed, the sampled options and the metrics of `inerter ride`
    (weighted_body_acceleration_rms_m_s2, suspension_travel_rms_m,
    dynamic_tyre_load_rms_N, mean_mr_power_W, ...).  Structure rows: seed, options, and
    the controlled metrics of `inerter structure` per storey (peak_drift_m_1, ...).
    A killed sweep resumes from OUTPUT.parts/ when run again with the same arguments.
    """
    from rich.progress import Progress

    from .sweep import SweepSpec, load_config, run_sweep
    from .sweep_systems import system

    cfg = load_config(config) if config else {}
    for k, v in flags.items():
        if v is not None:
            cfg[k] = v
    if system_ is not None:
        cfg["system"] = system_
    if records:
        cfg["records"] = list(records)
    if "records" in cfg:
        cfg["records"] = _expand_records(cfg["records"])
    output = output or cfg.pop("output", None)
    cfg.pop("output", None)
    scheduler = scheduler or cfg.pop("scheduler", None)
    cfg.pop("scheduler", None)
    sys_ = system(str(cfg.pop("system", "rig")))
    spec_keys = {"samples", "duration", "seed", "design", "chunk_size", "model", "seeds",
                 "records"}
    ranges, fixed = {}, {}
    for k in [k for k in cfg if k not in spec_keys]:
        o = sys_.options.get(k)
        (fixed if o is not None and not o.rangeable else ranges)[k] = cfg.pop(k)
    spec = SweepSpec(ranges=ranges, fixed=fixed, system=sys_.name, **cfg)
    if not output:
        raise click.UsageError("give --output (or output in the [sweep] table).")
    if not ranges and spec.seeds is None and spec.records is None:
        raise click.UsageError("nothing to sweep: give at least one parameter range" +
                               (" or --seeds." if sys_.seeded else "."))
    with Progress(transient=True) as prog:
        task = prog.add_task(f"{sys_.name} sweep", total=None)
        df = run_sweep(spec, output, scheduler=scheduler,
                       progress=lambda d, n: prog.update(task, completed=d, total=n))
    click.echo(f"wrote {output}: {len(df)} runs in {df.attrs['wall_time_s']:.1f} s, "
               f"{int((df['status'] != 0).sum())} failed")


@cli.command()
@click.argument("records", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--output", type=click.Path(dir_okay=False), required=True,
              help="fit.json to write (values, standard errors, correlations, residuals).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Image overlaying measured and fitted force per record.")
@click.option("--report", "report_path", type=click.Path(dir_okay=False), default=None,
              help="Markdown table of the fit.")
@click.option("--friction", type=float, default=None, callback=_nonneg,
              help="Hold the inherent friction f [N] fixed (default: from a slow 0 A record "
              "among RECORDS, else fitted with F_MR(0 A) = 0).")
@click.option("--fit-inertance", is_flag=True, help="Also fit the inertance b.")
@click.option("--inertance", type=float, default=None, callback=_positive,
              help="Inertance b [kg] (held fixed unless --fit-inertance; prototype 600).")
@click.option("--transient", type=float, default=None, callback=_nonneg,
              help="Seconds excluded at the start of each record (default one period, >= 1 s).")
@click.option("--columns", default=None,
              help="Map the records' own columns and units onto the package's: "
              "NAME=COLUMN[*SCALE],... with NAME in time_s, x1_m (or displacement_m), "
              "velocity_m_s, force_N, current_A, voltage_V; e.g. "
              "time_s=t,displacement_m=D*0.01,force_N=F.")
@click.option("--model", default="eq7", show_default=True,
              help="eq7 (the paper's eq. 7 fit), or one or more of bingham, dahl, lugre, bouc-wen, "
              "spencer (comma-separated: fitted side by side and compared).")
@click.option("--validate", type=click.Path(dir_okay=False), default=None,
              help="A second record to judge the --model fits on (default: the held-out end "
              "of the record).")
@click.option("--train-fraction", type=float, default=None,
              help="Share of the record the --model fits see (default 0.6; 1 with --validate).")
@click.option("--global-search", is_flag=True,
              help="Start the --model fits with a differential evolution around Spencer et "
              "al.'s values (slower; for records far from them).")
def identify(records, output, plot, report_path, friction, fit_inertance, inertance, transient,
             columns, model, validate, train_fraction, global_search):
    """Fit eq. 7 (k_s, c_s, F_MR per current, offset) to measured rig RECORDS (CSV), or
    with --model the phenomenological MR-damper models to one record.

    For eq. 7 each CSV needs time_s, x1_m, force_N and may have current_A (else the file
    name is the current level's key).  A slow (<= 0.2 Hz) record at 0 A, if present,
    gives the friction first, as the paper does, and is left out of the joint fit.

    With --model bingham,bouc-wen,spencer (any of them) the record needs a velocity and
    a command voltage as well (--columns maps them); each model is fitted to the first
    --train-fraction of it and judged on the rest, or on --validate OTHER.csv.
    """
    from .io import parse_column_map, read_record, save_figure, write_text

    cmap = parse_column_map(columns) if columns is not None else None
    names = [m.strip() for m in model.split(",") if m.strip()]
    if names != ["eq7"]:
        return _identify_models(records, names, cmap, validate, train_fraction, global_search,
                                output, plot, report_path, friction=friction,
                                fit_inertance=fit_inertance, inertance=inertance,
                                transient=transient)
    if validate is not None or train_fraction is not None or global_search:
        raise click.UsageError("--validate, --train-fraction and --global-search are for --model "
                               "bingham, bouc-wen or spencer (eq7 fits every record).")
    from .identify import identify_rig

    ident = identify_rig([read_record(p, columns=cmap) for p in records], friction=friction,
                         fit_inertance=fit_inertance, inertance=inertance, transient=transient)
    fit = ident.fit
    write_text(ident.to_json(), output)
    if report_path:
        write_text(ident.to_markdown(), report_path)
    if plot:
        from .plotting import fit_overlay

        fig, _ = fit_overlay(ident.records, fit)
        save_figure(fig, plot, dpi=100)
    ks, cs = fit.values["screw_stiffness_N_per_m"], fit.values["screw_damping_Ns_per_m"]
    click.echo(f"wrote {output}: k_s = {ks:.4g} N/m, c_s = {cs:.4g} N s/m, friction "
               f"{ident.friction_note}; " + ", ".join(
                   f"F_MR[{lvl}] = {fit.values[f'mr_force_N[{lvl}]']:.1f} N"
                   for lvl in sorted(set(fit.levels.values()))))


def _identify_models(records, names, cmap, validate, train_fraction, global_search, output, plot,
                     report_path, **eq7_only):
    from .io import read_record, save_figure, write_text
    from .mrmodels import MODELS, compare_models

    given = [f"--{k.replace('_', '-')}" for k, v in eq7_only.items() if v not in (None, False)]
    if given:
        raise click.UsageError(f"{', '.join(given)} apply to --model eq7 only.")
    unknown = [m for m in names if m not in MODELS]
    if unknown or not names:
        raise click.BadParameter(f"unknown model(s) {', '.join(unknown) or '(none)'}; use eq7 or "
                                 f"any of {', '.join(MODELS)}.", param_hint="'--model'")
    if len(records) != 1:
        raise click.UsageError(f"--model {','.join(names)} fits one record (got {len(records)}); "
                               "give a second one with --validate.")
    rec = read_record(records[0], columns=cmap)
    other = read_record(validate, columns=cmap) if validate else None
    from rich.progress import Progress, TimeElapsedColumn

    # (one model's fit can take half a minute: the elapsed time shows it is moving)
    with Progress(*Progress.get_default_columns(), TimeElapsedColumn(), transient=True) as prog:
        task = prog.add_task("fitting", total=len(names))

        def fitting(done, total, model):
            prog.update(task, completed=done, description=f"fitting {model}" if model
                        else "fitted")

        comp = compare_models(names, rec, train_fraction=train_fraction, validate=other,
                              global_stage=global_search, progress=fitting)
    write_text(comp.to_json(), output)
    if report_path:
        write_text(comp.to_markdown(), report_path)
    if plot:
        from .plotting import model_comparison_figure

        target = other or rec
        preds = {m: f.force(target.time, target.x1, target.velocity, target.voltage)
                 for m, f in comp.fits.items()}
        # (the liveliest second of the data the fit did not see)
        fig, _ = model_comparison_figure(target, preds, within=None if other else comp.validation)
        save_figure(fig, plot, dpi=100)
    click.echo(f"wrote {output}: " + ", ".join(
        f"{m} NRMSE {f.nrmse_train:.3f} train / "
        + ("-" if f.nrmse_validation is None else f"{f.nrmse_validation:.3f}") + " validation"
        for m, f in comp.fits.items()) + f"; best {comp.best}")


@cli.command()
@click.argument("fit", type=click.Path(dir_okay=False))
@click.argument("record", type=click.Path(dir_okay=False))
@click.option("--columns", default=None, help="Column map of RECORD, as for identify.")
@click.option("--model", default=None, help="Which model of FIT (default its best).")
@click.option("--output", type=click.Path(dir_okay=False), required=True,
              help="CSV with time_s, force_N (when measured) and predicted_force_N.")
def predict(fit, record, columns, model, output):
    """Predict a record's force with a model fitted by `identify --model` (prints the NRMSE
    where the record has a measured force)."""
    import numpy as np
    import pandas as pd

    from .io import parse_column_map, read_record, write_csv
    from .mrmodels import load_fits, nrmse

    fits = load_fits(fit)
    name = model or fits["best"]
    if name not in fits["fits"]:
        raise click.BadParameter(f"{fit} has no fit of {name!r} (it has "
                                 f"{', '.join(fits['fits'])}).", param_hint="'--model'")
    if columns is None:
        raise click.UsageError("predict needs --columns (time_s, x1_m or displacement_m, "
                               "velocity_m_s, voltage_V, and force_N if measured).")
    rec = read_record(record, columns=parse_column_map(columns), require_force=False)
    if rec.velocity is None or rec.voltage is None:
        raise click.UsageError(f"{record}: predicting with {name!r} needs velocity_m_s and "
                               "voltage_V columns (map them with --columns).")
    f = fits["fits"][name].force(rec.time, rec.x1, rec.velocity, rec.voltage)
    measured = bool(np.all(np.isfinite(rec.force)))
    cols = {"time_s": rec.time, "force_N": rec.force, "predicted_force_N": f}
    if not measured:
        cols.pop("force_N")
    write_csv(pd.DataFrame(cols), output)
    click.echo(f"wrote {output}: {name} " + (f"NRMSE {nrmse(rec.force, f):.3f} on {rec.name}"
                                             if measured else f"force of {rec.name} (no measured "
                                             "force to compare)"))


@cli.command()
@click.option("--output", type=click.Path(file_okay=False), default="report", show_default=True,
              help="Folder for report.md and the figures.")
@click.option("--mr-record", type=click.Path(dir_okay=False, exists=True), default=None,
              help="A real MR-damper record (e.g. Dyke's ranran_50.csv): adds a section with "
              "the Bingham, Bouc-Wen and Spencer models fitted to it.")
@click.option("--mr-columns", default=None,
              help="Column map of --mr-record (default Dyke's: t, D [cm], V [cm/s], Y [V], F [N]).")
def reproduce(output, mr_record, mr_columns):
    """Regenerate the paper's figures and check its statements (writes DIR/report.md)."""
    from .report import reproduce as _reproduce

    click.echo(f"reproducing Zhong et al. (2019) into {output}/ ...")
    path = _reproduce(Path(output), progress=click.echo, mr_record=mr_record,
                      mr_columns=mr_columns)
    click.echo(f"wrote {path}")


@cli.command()
@click.argument("names", nargs=-1)
@click.option("--output", type=click.Path(file_okay=False), default=None,
              help="Folder to copy the sample files into (created if need be); without it "
              "the samples are listed.")
def samples(names, output):
    """The sample data shipped with the package (rig records, a PEER AT2 ground motion, a
    ride time series, an MR-damper record): listed, or copied into --output (all of them,
    or the NAMES given), so that every example of the README runs from an empty folder."""
    from .samples import SAMPLES, copy_samples, sample_path

    for n in names:
        sample_path(n)  # (an unknown name: one line naming the choices)
    if output is None:
        for n in names or SAMPLES:
            click.echo(f"{n:<28s} {SAMPLES[n]}")
        return
    new = [p.name for p in copy_samples(output, names)]
    there = len(dict.fromkeys(names or SAMPLES)) - len(new)
    click.echo(f"wrote {len(new)} sample file(s) into {output}/"
               + (f": {', '.join(new)}" if new else "")
               + (f" ({there} already there, the same)" if there else ""))


def main():  # console-script entry point
    # files only: no window, no GUI toolkit.  The backend is named for matplotlib to read
    # when a command imports it, not set by importing it here: that import is 0.14 s of
    # every command's start, and most commands draw nothing
    if "matplotlib" not in sys.modules:
        import os

        os.environ["MPLBACKEND"] = "Agg"
    elif "matplotlib.pyplot" not in sys.modules:
        import matplotlib

        matplotlib.use("Agg")
    cli.main()


if __name__ == "__main__":  # pragma: no cover
    main()
