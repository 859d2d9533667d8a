"""The jitted code: arrays and integer codes in, arrays and counts out.

Nothing here validates its input (Numba does no bounds checks); the public functions of
:mod:`astar_study.search` and :mod:`astar_study.batch` convert and check first.

Modules, from the bottom up: :mod:`.jit` (options, intrinsics, codes), :mod:`.moves`
(neighbours, corner rules, costs, heuristics, exact octile arithmetic), :mod:`.paths`
(trace rows, path read-back), :mod:`.costmaps` (a costmap's one checking pass),
:mod:`.queues` (the open lists), :mod:`.state` (the
workspace arrays), :mod:`.core` (the best-first search), :mod:`.batch` (many queries per
call); :mod:`.jps` and :mod:`.theta` (kernels of their own), :mod:`.dstar` (D* Lite and
LPA*, incremental, on the keyed heap of :mod:`.keyed`), :mod:`.robot` (the robot's loop
of :func:`astar_study.navigate`, compiled) and :mod:`.plain` (the straightforward
yardstick) build on them.
"""

from . import batch, core, costmaps, jit, keyed, moves, paths, queues, state  # noqa: F401
from .batch import (  # noqa: F401
    batch_search,
    repeat_search,
)
from .core import (  # noqa: F401
    CHILD_MIN_F,
    CHILD_MIN_H,
    CHILD_MIN_H_ANY,
    CHILD_NONE,
    CODE_FIELDS,
    Costs,
    Query,
    Result,
    Rule,
    best_first,
    queue_of,
)
from .costmaps import WHOLE_LIMIT, scan_costs  # noqa: F401
from .jit import (  # noqa: F401
    EV_GOAL,
    EV_GOAL_T,
    EV_POP,
    EV_POP_T,
    EV_PUSH,
    EV_PUSH_T,
    EV_REOPEN,
    EV_UPDATE,
    FOUND,
    INNER,
    JIT,
    NO_CELL,
    NO_ROOM,
    NO_ROW,
    NO_TRACE,
    NOT_FOUND,
    OUT_OF_MEMORY,
    PARENT_CYCLE,
    TRACE_COLUMNS,
    U0,
    U1,
    ChildRule,
    Codes,
    as_python,
    fetch_add,
    leading_zeros,
    trailing_zeros,
)
from .moves import (  # noqa: F401
    CONN4_BITS,
    COUNT_MASK,
    DC4,
    DC8,
    DR4,
    DR8,
    MAX_SCALE,
    MOVES,
    SQRT2,
    corner_ok,
    corner_ok_py,
    count_scale,
    counts_priority,
    heuristic,
    heuristic_counts,
    octile_value,
    pack_counts,
    priority_from_counts,
    step_cost,
    unpack_counts,
)
from .paths import (  # noqa: F401
    NO_MOVE,
    parent_of,
    path_metrics,
    read_path,
    walk_back,
)
from .queues import (  # noqa: F401
    LAYER_RING,
    LAYER_SCALE,
    LAYER_SCRATCH,
    OPEN_LIST_DTYPES,
    RING,
    OpenList,
    Queue,
    bucket_ok,
    grown_heap,
    heap_arrays,
    layered_ok,
    make_room,
    push_entry,
    push_start,
    stale_by_f,
    tie_key,
)
from .state import (  # noqa: F401
    CELL_DTYPES,
    STAMP_LIMIT,
    Cells,
    restamp,
    workspace_arrays,
)
