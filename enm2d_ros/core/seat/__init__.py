"""T1 from the seat: a torso and seat-back model that produces T1's motion from a sled pulse.

* :mod:`.config`: the seat-file grammar (``config/seats/*.yaml``) and its typed result.
* :mod:`.torso`: the torso/seat-back equations of motion and their integration.
* :mod:`.motion`: :class:`SeatT1Motion`, the T1 motion the simulator and the nodes take.

docs/seat.md explains the mechanics, the choice of an uncoupled model and its error.
"""

from enm2d_ros.core.seat.config import SeatConfig, load_seat, seat_from_dict
from enm2d_ros.core.seat.motion import SeatT1Motion, pulse_t1_motion, seat_t1_motion
from enm2d_ros.core.seat.torso import TorsoSeatModel

__all__ = ['SeatConfig', 'SeatT1Motion', 'TorsoSeatModel', 'load_seat', 'seat_from_dict',
           'pulse_t1_motion', 'seat_t1_motion']
