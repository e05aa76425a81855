"""``enm2d simulate``: run one ENM-2D model under a sled pulse, write a CSV, print peaks."""

import os
import sys

from enm2d_ros.core.active_restraint import ActiveHeadRestraint, load_active_restraint
from enm2d_ros.core.conventions import MS_PER_S
from enm2d_ros.core.errors import ParameterError
from enm2d_ros.core.parameters import SPRING_ANGLE_UNIT_CHOICES, load_model
from enm2d_ros.core.pulses import make_pulse, parse_pulse_spec
from enm2d_ros.core.restraint import load_restraint
from enm2d_ros.core.seat.motion import describe_peaks, pulse_t1_motion
from enm2d_ros.core.simulate import DEFAULT_DT_S, simulate, summary_line

HELP = 'simulate an ENM-2D model under a sled pulse; write a CSV and print peak values'

MODELS_DIRS = (
    os.path.join(os.path.dirname(__file__), '..', '..', 'config', 'models'),   # source tree
    os.path.join(sys.prefix, 'share', 'enm2d_ros', 'config', 'models'),        # installed
)
RESTRAINTS_DIRS = tuple(os.path.join(os.path.dirname(folder), 'restraints')
                        for folder in MODELS_DIRS)
ACTIVE_RESTRAINTS_DIRS = tuple(os.path.join(os.path.dirname(folder), 'active_restraints')
                               for folder in MODELS_DIRS)


def add_arguments(parser):
    """Add this command's arguments to ``parser``."""
    parser.add_argument('model', help='model file (YAML), or a name in config/models: '
                                      'v1, v1b, v5b')
    parser.add_argument('--pulse', default='lab_standin',
                        help="pulse spec (docs/pulses.md), e.g. 'lab_standin' (default: the "
                             "synthetic 12 g, 10 km/h half-sine stand-in for the paper's LAB "
                             "pulse), 'half_sine:peak_g=12,delta_v_kmh=10,start_ms=0' or "
                             "'csv:path=pulse.csv,time_unit=ms,accel_unit=g'")
    parser.add_argument('--duration-ms', type=float, default=300.0,
                        help='simulated time, ms (default 300)')
    parser.add_argument('--output-ms', type=float, default=0.1,
                        help='output interval, ms (default 0.1: 10 kHz, enough for CFC 1000)')
    parser.add_argument('--dt-ms', type=float, default=DEFAULT_DT_S * MS_PER_S,
                        help=f'largest integration step, ms (default {DEFAULT_DT_S * 1e3:g})')
    parser.add_argument('--spring-angle-unit', choices=('rad', 'deg'),
                        help="override the model file's spring-law angle unit: "
                             + SPRING_ANGLE_UNIT_CHOICES)
    parser.add_argument('--gravity-mps2', type=float, help="override the model's gravity")
    parser.add_argument('--preload', choices=('on', 'off'),
                        help="override the model's static-equilibrium preload")
    parser.add_argument('--t1-model', metavar='SEAT_YAML',
                        help='T1 from a seat model (config/seats/*.yaml, docs/seat.md) '
                             'driven by the pulse, instead of the rigid ride')
    parser.add_argument('--restraint',
                        help='head restraint file (YAML), or a name in config/restraints, '
                             "e.g. 'passive_default' (default: no restraint)")
    parser.add_argument('--backset-mm', type=float,
                        help="override the restraint's backset, mm (needs --restraint)")
    parser.add_argument('--restraint-height-mm', type=float,
                        help="override the restraint's height above the head CG, mm (needs "
                             '--restraint)')
    parser.add_argument('--active-restraint', metavar='ACTIVE_YAML',
                        help='active head restraint law (YAML), or a name in '
                             "config/active_restraints, e.g. 'default': the restraint of "
                             '--restraint moves as the law says (closed loop, sample by '
                             'sample); the CSV gains the restraint pose columns')
    parser.add_argument('--out', required=True, help='CSV file to write (one column per '
                                                     'output channel, units in the names)')


def resolve_model_path(text, folders=MODELS_DIRS):
    """Return ``text`` if it is a file, else <folder>/<text>.yaml if that exists.

    ``folders``: config/models (default) or RESTRAINTS_DIRS, source tree then installed.
    """
    if os.path.isfile(text):
        return text
    for folder in folders:
        candidate = os.path.join(folder, f'{text}.yaml')
        if os.path.isfile(candidate):
            return os.path.normpath(candidate)
    return text     # load_model / load_restraint report the missing file


def load_restraint_args(args):
    """Return the Restraint the arguments ask for, or None; ParameterError on bad input."""
    if args.restraint is None:
        if args.backset_mm is not None or args.restraint_height_mm is not None:
            raise ParameterError('--backset-mm and --restraint-height-mm need --restraint')
        return None
    return load_restraint(resolve_model_path(args.restraint, RESTRAINTS_DIRS),
                          backset_mm=args.backset_mm, height_mm=args.restraint_height_mm)


def make_motion(spec, seat=None, t_end_s=None):
    """T1 motion for a pulse spec: the rigid ride, or the seat model ``seat`` to ``t_end_s``."""
    return pulse_t1_motion(make_pulse(parse_pulse_spec(spec)), seat, t_end_s)


def run(args):
    """Run the simulation; return the exit status."""
    overrides = {}
    if args.spring_angle_unit:
        overrides['spring_angle_unit'] = args.spring_angle_unit
    if args.gravity_mps2 is not None:
        overrides['gravity_mps2'] = args.gravity_mps2
    if args.preload:
        overrides['preload'] = args.preload == 'on'
    model = load_model(resolve_model_path(args.model), **overrides)
    model = model.with_restraint(load_restraint_args(args))
    motion = make_motion(args.pulse, args.t1_model, args.duration_ms / MS_PER_S)
    if args.t1_model:
        print(describe_peaks(motion))
    controller = active_restraint_arg(args)
    result = simulate(model, motion, args.duration_ms / MS_PER_S, args.output_ms / MS_PER_S,
                      dt_s=args.dt_ms / MS_PER_S, controller=controller)
    result.to_csv(args.out)
    print(summary_line(result))
    if controller is not None:
        print(describe_trigger(controller))
    return 0


def active_restraint_arg(args):
    """Return the ActiveHeadRestraint of ``--active-restraint`` (needs --restraint), or None."""
    if args.active_restraint is None:
        return None
    if args.restraint is None:
        raise ParameterError('--active-restraint needs --restraint (the restraint it moves)')
    return ActiveHeadRestraint(load_active_restraint(
        resolve_model_path(args.active_restraint, ACTIVE_RESTRAINTS_DIRS)))


def describe_trigger(controller):
    """One line: the law and when it triggered (or that it did not)."""
    t = controller.trigger_time_s
    when = ('did not trigger' if t is None else
            f'triggered at {t * MS_PER_S:.2f} ms, stroke reached at '
            f'{(t + controller.params.delay_s + controller.params.travel_s) * MS_PER_S:.2f} ms')
    return f'{controller.describe()}: {when}'
