"""What a factor name changes: one registered group per prefix (``pulse.``, ``model.``...).

A study factor is ``GROUP.NAME`` (``pulse.peak_g``, ``model.B2_C7/T1``,
``model.spring_angle_unit``, ``restraint.backset_mm``). A group is one small class with
``check(name, base)`` (refuse a name this base cannot vary, with a message naming it) and
``apply(case, values)`` (return the case with those factors set); :func:`register` adds
it. A run's :class:`Case` starts from the study's base and passes through every group in
registration order, so a new group is one class plus one ``register`` call (as the
active restraint's and the seat's below are).

``restraint.KEY`` names a key of the restraint file (``backset_mm``, ``height_mm``,
``k_npm``... in the file's units, core/restraint.py): ``Restraint.with_values`` sets it and
validates it like the file, and the case's model is ``base_model.with_restraint(...)``.

``active_restraint.KEY`` names a key of the active head restraint file (``delay_ms``,
``travel_ms``, ``stroke_forward_mm``..., ``profile`` as levels; core/active_restraint.py):
the file's mapping with the key set goes through ``active_restraint_from_dict`` again, so a
value is checked exactly as in the file. ``seat.PATH`` names a numeric field of the seat
file by the dotted path the seat loader names in its messages (``torso.mass_kg``,
``seat.foam.force_at_10mm_n``, ``torso.ramping.stiffness_npm``; core/seat/config.py); the
file's mapping with the field set goes through ``seat_from_dict`` again. Both groups keep
the file's parsed mapping in the case (``active_restraint_file``, ``seat_file``) so that a
value the study does not vary is the file's, bit for bit.
"""

import copy
import dataclasses
import numbers

from enm2d_ros.core.active_restraint import VALUE_KEYS, active_restraint_from_dict
from enm2d_ros.core.errors import Enm2dError, ParameterError
from enm2d_ros.core.parameters import Model, ModelOptions
from enm2d_ros.core.pulses import make_pulse
from enm2d_ros.core.seat import pulse_t1_motion, seat_from_dict


@dataclasses.dataclass(frozen=True)
class Case:
    """What one run simulates: a model, a pulse spec and what the study adds to them.

    A head restraint, an active head restraint law moving it, a seat model giving T1's
    motion: each None when the study has none.

    Attributes
    ----------
    model : Model
        The model, with the restraint attached when there is one.
    pulse_spec : dict
        Pulse spec (docs/pulses.md) of the sled pulse.
    restraint : object or None
        The restraint before it is attached (its ``with_values`` is what restraint factors
        change); None without a restraint.
    active_restraint : ActiveRestraintParams or None
        The law of an active head restraint (core/active_restraint.py) moving ``restraint``
        in a closed loop; None for a fixed restraint.
    active_restraint_file : dict or None
        The active restraint file's mapping (file units) the law was built from.
    seat : SeatConfig or None
        The seat model T1 moves with (core/seat/); None: T1 rides the seat rigidly.
    seat_file : dict or None
        The seat file's mapping the seat was built from.
    """

    model: Model
    pulse_spec: dict
    restraint: object = None
    active_restraint: object = None
    active_restraint_file: dict = None
    seat: object = None
    seat_file: dict = None

    def motion_key(self):
        """Return a hashable key equal for equal T1 motions (one motion object per key).

        Equal pulse specs and equal seats (SeatConfig compares by value).
        """
        return (tuple(sorted((k, str(v)) for k, v in self.pulse_spec.items())), self.seat)

    def motion(self, t_end_s):
        """Return the T1 motion of this case up to ``t_end_s``, as ``enm2d simulate``.

        ``pulse_t1_motion``: without a seat T1 rides the sled (``SeatRideMotion``); with one
        the seat model's T1 (``SeatT1Motion``), as ``enm2d simulate --t1-model``.
        """
        return pulse_t1_motion(make_pulse(self.pulse_spec), self.seat, t_end_s)


class PulseFactors:
    """``pulse.KEY``: a key of the pulse spec (``peak_g``, ``delta_v_kmh``..., ``kind``)."""

    name = 'pulse'

    def check(self, name, base, value):
        """Refuse a key the base pulse cannot take at ``value`` (message names the key)."""
        spec = dict(base.pulse_spec, **{name: value})
        make_pulse(spec)

    def apply(self, case, values):
        """Return ``case`` with the pulse spec keys ``values`` set."""
        if not values:
            return case
        return dataclasses.replace(case, pulse_spec=dict(case.pulse_spec, **values))


_OPTION_NAMES = tuple(f.name for f in dataclasses.fields(ModelOptions))


class ModelFactors:
    """``model.NAME``: a design variable (``B2_C7/T1``, ``k_v``) or a model option."""

    name = 'model'

    def check(self, name, base, value):
        """Refuse an unknown design variable or option; check ``value`` is accepted."""
        if name in _OPTION_NAMES:
            base.model.with_options(**{name: value})
            return
        if name not in base.model.design_variable_names():
            raise ParameterError(
                f'not a design variable of model {base.model.name!r} nor a model option '
                f'(options: {", ".join(_OPTION_NAMES)}; variables like B2_C7/T1, k_v: see '
                'Model.design_variable_names)')
        base.model.with_values({name: value})

    def apply(self, case, values):
        """Return ``case`` with the model's variables and options ``values`` set."""
        options = {k: v for k, v in values.items() if k in _OPTION_NAMES}
        variables = {k: v for k, v in values.items() if k not in _OPTION_NAMES}
        model = case.model
        if variables:
            model = model.with_values(variables)
        if options:
            model = model.with_options(**options)
        return case if model is case.model else dataclasses.replace(case, model=model)


def _need_study_key(value, what, key, folder):
    """Refuse a group's factor when the base case lacks ``what`` (the study key ``key``)."""
    if value is None:
        noun = what.split(' ', 1)[1]
        raise ParameterError(f'{noun} factors need {what}: give the study key "{key}" '
                             f'({what} file or a name in config/{folder})')


class RestraintFactors:
    """``restraint.KEY``: a key of the restraint file (``backset_mm``, ``height_mm``...)."""

    name = 'restraint'

    def check(self, name, base, value):
        """Refuse a restraint factor without a study restraint, or a key or value it refuses."""
        _need_study_key(base.restraint, 'a restraint', 'restraint', 'restraints')
        if name in _TEXT_KEYS:
            raise ParameterError(f'{name!r} is not a number a study can vary')
        base.restraint.with_values({name: value})

    def apply(self, case, values):
        """Return ``case`` with the restraint's ``values`` set and attached to the model."""
        if not values:
            return case
        restraint = case.restraint.with_values(values)
        return dataclasses.replace(case, restraint=restraint,
                                   model=case.model.with_restraint(restraint))


_TEXT_KEYS = ('name', 'source', 'law', 'attachment', 'sources')
"""Restraint file keys that are not numbers (a study varies numbers only)."""

ACTIVE_RESTRAINT_KEYS = VALUE_KEYS
"""Keys of an active restraint file a study can vary (``profile``: levels of its names)."""


class ActiveRestraintFactors:
    """``active_restraint.KEY``: a key of the active restraint file (``delay_ms``...)."""

    name = 'active_restraint'

    def check(self, name, base, value):
        """Refuse without a study active restraint, an unknown key or a refused value."""
        _need_study_key(base.active_restraint, 'an active restraint', 'active_restraint',
                        'active_restraints')
        if name not in ACTIVE_RESTRAINT_KEYS:
            raise ParameterError(f'unknown key {name!r} of an active restraint (a study '
                                 f'varies {", ".join(ACTIVE_RESTRAINT_KEYS)})')
        self.apply(base, {name: value})

    def apply(self, case, values):
        """Return ``case`` with the law's file keys ``values`` set (checked like the file)."""
        if not values:
            return case
        raw = dict(case.active_restraint_file, **values)
        law = active_restraint_from_dict(raw, f'active restraint {case.active_restraint.name!r}')
        return dataclasses.replace(case, active_restraint=law, active_restraint_file=raw)


_SEAT_TEXT_SECTIONS = ('sources', 'illustrative')


def seat_numeric_fields(raw, path=''):
    """Return the dotted paths of the numeric fields of a seat file's mapping, file order.

    A pair (``[x, z]``) and a text are not numeric fields; ``sources`` and ``illustrative``
    are not searched.
    """
    fields = []
    for key, value in raw.items():
        where = f'{path}.{key}' if path else str(key)
        if not path and key in _SEAT_TEXT_SECTIONS:
            continue
        if isinstance(value, dict):
            fields.extend(seat_numeric_fields(value, where))
        elif isinstance(value, numbers.Real) and not isinstance(value, bool):
            fields.append(where)
    return fields


def with_seat_values(seat_file, values, where):
    """Return ``seat_file`` (a seat file's mapping) with dotted-path ``values`` set (a copy).

    Raises ParameterError naming a path that is not a numeric field of the file.
    """
    raw = copy.deepcopy(seat_file)
    fields = seat_numeric_fields(seat_file)
    for path, value in values.items():
        if path not in fields:
            raise ParameterError(f'{where}: {path!r} is not a numeric field of the seat file '
                                 f'(fields: {", ".join(fields)})')
        *sections, key = path.split('.')
        target = raw
        for section in sections:
            target = target[section]
        target[key] = value
    return raw


class SeatFactors:
    """``seat.PATH``: a numeric field of the seat file (``torso.mass_kg``...)."""

    name = 'seat'

    def check(self, name, base, value):
        """Refuse without a study seat, a path naming no numeric field or a refused value."""
        _need_study_key(base.seat, 'a seat', 'seat', 'seats')
        self.apply(base, {name: value})

    def apply(self, case, values):
        """Return ``case`` with the seat fields ``values`` set (checked like the file)."""
        if not values:
            return case
        raw = with_seat_values(case.seat_file, values, case.seat.path)
        return dataclasses.replace(case, seat=seat_from_dict(raw, case.seat.path),
                                   seat_file=raw)


FACTOR_GROUPS = {}
"""Group name -> group object, in the order cases pass through them."""


def register(group):
    """Add a factor group (an object with ``name``, ``check`` and ``apply``)."""
    FACTOR_GROUPS[group.name] = group


register(PulseFactors())
register(ModelFactors())
register(RestraintFactors())
register(ActiveRestraintFactors())
register(SeatFactors())


def split_key(key):
    """Split ``'group.name'`` into its parts; raise ParameterError naming a bad key."""
    group, dot, name = str(key).partition('.')
    if not dot or not name:
        raise ParameterError(f'factor {key!r}: expected GROUP.NAME, e.g. pulse.peak_g, '
                             f'model.B2_C7/T1 (groups: {", ".join(FACTOR_GROUPS)})')
    if group not in FACTOR_GROUPS:
        raise ParameterError(f'factor {key!r}: unknown factor group {group!r} (known: '
                             f'{", ".join(FACTOR_GROUPS)})')
    return group, name


def check_factor(key, base, value):
    """Check that factor ``key`` can take ``value`` on ``base``; the message names the key."""
    group, name = split_key(key)
    try:
        FACTOR_GROUPS[group].check(name, base, value)
    except Enm2dError as error:
        raise ParameterError(f'factor {key!r} = {value!r}: {error}') from None


def resolve_case(base, values):
    """Return the :class:`Case` of one run: ``base`` with the factor ``values`` applied.

    Parameters
    ----------
    base : Case
    values : mapping of str to value
        Factor key (``group.name``) to its value in this run.
    """
    by_group = {name: {} for name in FACTOR_GROUPS}
    for key, value in values.items():
        group, name = split_key(key)
        by_group[group][name] = value
    case = base
    for group_name, group in FACTOR_GROUPS.items():
        case = group.apply(case, by_group[group_name])
    return case
