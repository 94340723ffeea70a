"""Parameter sweeps: grids and seeded Monte Carlo over scenario fields, resumable, in parallel.

A sweep is a list of :class:`Point` (one scenario each) built by :func:`grid`
or :func:`monte_carlo` from base scenarios and the fields to vary
(:func:`parse_vary` reads ``"param_error=-0.95:0.95:21"``).  :func:`sweep` runs
them on a local process pool (default, one process per core) or on a Dask
cluster (``scheduler="tcp://..."``, needs the ``cluster`` extra) and returns one
row per point as a ``pandas.DataFrame``:

=================== ==================================================================
column              meaning
=================== ==================================================================
index               position of the point in the sweep
point_id            digest of the point's scenario (what makes a rerun skip it)
name, controller    the scenario's name and its controller
seed                the seed of random parameter errors and of noise
<varied fields>     the value of each varied field
status              ``complete``, ``diverged``, ``singular`` (a singular (estimated)
                    Jacobian stopped it), ``unreachable`` (path out of the workspace),
                    ``invalid`` (a setting refused when the run was built, e.g. a gain ≤ 0),
                    ``error`` (anything else went wrong; the reason names it)
reason              why it failed (empty when complete)
settling_time_s     first time after which the error stays within 1 mm (NaN: never)
rms_error_m         RMS of the error norm over the last third of the run
max_error_m         its maximum over the last third
final_error_m       error norm at the end
rms_orientation_error_deg, max_orientation_error_deg, final_orientation_error_deg
                    the same for the orientation error of a 6-D pose task (degrees;
                    NaN for a position task)
peak_torque_max_Nm  largest |u| over joints and time
peak_over_limit     largest peak |u| / URDF effort limit over joints (> 1: exceeded)
torque_tv_max_Nm_per_s  torque total variation per second, largest over joints
ripple_rms_max_Nm   torque ripple RMS after the transient (:mod:`cartesian_smc.study.metrics`),
                    largest over joints
ripple_max_fraction the ripple's peak-to-peak over the joint's effort limit, largest over
                    joints (NaN without limits)
chatters            that fraction exceeds ``metrics.CHATTERING_LIMIT_FRACTION`` (1 %)
error_at_t_b_m      error norm at the TBG's deadline t_b (NaN for other controllers)
control_energy_N2m2s  ∫ uᵀu dt
min_position_margin_rad  smallest distance of any joint to its URDF position limits along the
                    run (rad or m; < 0: outside; NaN: no joint has limits)
max_speed_over_limit  largest peak |q̇_i| / velocity limit over joints (> 1: exceeded; NaN:
                    no velocity limits)
min_manipulability  smallest √det(J Jᵀ) of the task Jacobian at 50 samples of the run
                    (:mod:`cartesian_smc.study.limit_metrics`, ``rows.ROW_SAMPLES``)
meets_claim         the paper's claim for this controller holds (False for baselines; see
                    :func:`cartesian_smc.study.report.rule_table`: the error stays within
                    1 mm over the last third, for the TBG from t_b on)
=================== ==================================================================

A failed point is a row, not a crash of the sweep.  With an output folder,
rows are appended to ``rows.csv`` as points finish; a rerun with the same
folder skips the points already there, so an interrupted sweep loses nothing
(a line cut by a kill is dropped and its point rerun).  ``sweep.json`` in the
folder records which points the sweep holds (and the package version that
computed them), and a different sweep is refused there.  Rows depend only on
their scenario, so the table of an interrupted and resumed sweep equals that
of an uninterrupted one.

A folder is written by one writer at a time: ``writer.lock`` is locked while a
sweep runs (the lock dies with its process; the file is removed when the sweep
ends), and a second sweep or a ``simulate`` run started on the same folder is
refused with the holder's process id, as a sweep is while a run holds the
folder (both take that lock).  Neither ``writer.lock`` nor ``rows.csv`` is opened
through a link, or when it is a hard link to another file
(:mod:`cartesian_smc.io.locks`, :func:`~cartesian_smc.io.files.open_append`).  Lines of

The package, by concern: :mod:`.grid` (the fields, their values, the points),
:mod:`.rows` (a point simulated into a row), :mod:`.batches` (points cut into
batches by estimated cost), :mod:`.executors` (local pool, Dask), :mod:`.table`
(``rows.csv``, its checks and lock), :mod:`.run` (:func:`sweep`) and
:mod:`.figures`.
"""

from .batches import BATCH_SIZE, STEP_COST_US, batch_cost, chunks
from .executors import check_scheduler
from .figures import sweep_figures
from .grid import FIELDS, MAX_POINTS, Point, Vary, concatenate, grid, monte_carlo, parse_vary
from .rows import STATUSES, outcome_columns, point_row, run_point, run_points
from .run import sweep
from .table import check_folder, load

__all__ = [
    "FIELDS",
    "Vary",
    "Point",
    "parse_vary",
    "grid",
    "monte_carlo",
    "concatenate",
    "load",
    "check_folder",
    "run_point",
    "sweep",
    "sweep_figures",
    "MAX_POINTS",
    "run_points",
    "point_row",
    "outcome_columns",
    "STATUSES",
    "BATCH_SIZE",
    "STEP_COST_US",
    "chunks",
    "batch_cost",
    "check_scheduler",
]
