"""Run one simulation (or any function) in a child process, so a bad FMU cannot take vib down.

FMUs are native code from suppliers: a segfault, an ``abort()``, an endless ``doStep`` or a
runaway allocation in one of them must end *that run* with a clear error and leave the
caller (a study, ``vib check``) running. :func:`run_isolated` runs ``fn(*args, **kwargs)``
in a fresh child process ("forkserver" start method where available, else "spawn"; plain
fork only of a light process that has loaded no FMU, ``fork=True``, since fmpy changes the
working directory and FMUs keep process-global state):

* a **wall-clock timeout** kills the child and raises :class:`~vib.errors.RunTimeoutError`
  with the limit and the last simulated time. Its clock starts when the child is *ready*:
  its tracker holds a time (the first communication point: FMUs loaded and instantiated)
  or ``fn`` called :meth:`IsolationContext.ready`; start-up and loading have a limit of
  their own, ``max(timeout, startup_timeout)`` (60 s by default), so a loaded machine
  cannot eat into a run's time. ``timeout="auto"`` takes the limit the child proposes
  from its grid (:func:`auto_timeout`: 600 s + 10 ms per component and step);
* an optional **memory limit** caps the growth of the child's address space
  (``RLIMIT_AS``): ``memory_limit_mb`` is added to the address space the child has when it
  starts ``fn`` (the interpreter, numpy, ... are already mapped); a ``MemoryError`` becomes
  :class:`~vib.errors.MemoryLimitError`;
* a child that dies without a result gives :class:`~vib.errors.FMUCrashError`:
  ``FMU <instance> (<file>) crashed with signal 11 (SIGSEGV) near t=<time> s``.

Which instance and which time: the child gets a :class:`Tracker` in shared memory (two
ctypes fields, so that the master's ``tracker.instance = i`` / ``tracker.time = t`` are
plain memory writes) and announces its components' names and files to the parent through a
pipe (:meth:`IsolationContext.announce`) before it calls into them, so the parent can still
name the culprit after the child is gone. :func:`simulate_isolated` wires this into
:func:`vib.simulation.simulate`; a function of its own that runs under :func:`run_isolated`
gets the same with ``simulate(..., **tracking())``.

A :class:`~vib.errors.VibError` raised in the child is raised again in the parent with the
same type, message and attributes (the child's traceback is attached as a note); the
child's log records are logged again in the parent, under their own logger names. Other
exceptions are re-raised as they are when they can be pickled, else as ``RuntimeError``
with the child's traceback.

Arguments and results cross the process boundary by pickling: ``fn`` must be a module-level
function, and arguments must be picklable (paths and plain data, no open FMUs). The child
starts with the parent's environment variables (``os.environ`` as of the call) and
``sys.path``; its temporary files (extracted FMUs) go to a private folder that the parent
removes when the child has ended, also after a crash or a kill.

Signals: children ignore SIGINT (Ctrl-C reaches the whole process group; the parent decides
and kills them), so an interrupt prints no traceback from a child. A ``KeyboardInterrupt``
or any exception in the parent while it waits kills the child and removes its folder
(``vib`` turns SIGTERM into such an exception). A child whose parent is gone (``kill -9``
of vib) removes its own folder and exits; it never writes a ``BrokenPipeError`` traceback.
Only what a SIGKILLed parent made itself (multiprocessing's ``pymp-*`` folder) can stay.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import logging
import math
import multiprocessing
import os
import pickle
import shutil
import signal
import sys
import tempfile
import threading
import time as _time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from vib.errors import FMUCallError, FMUCrashError, MemoryLimitError, RunTimeoutError, VibError
from vib.fileio import current_umask

if TYPE_CHECKING:
    from vib.architecture import Architecture
    from vib.graph import ComponentPlan
    from vib.record import RunResult

__all__ = [
    "AUTO_TIMEOUT_FLOOR",
    "AUTO_TIMEOUT_PER_STEP",
    "STARTUP_TIMEOUT",
    "IsolationContext",
    "Tracker",
    "auto_timeout",
    "grid_steps",
    "isolation_context",
    "new_tracker",
    "propose_grid_timeout",
    "run_isolated",
    "simulate_isolated",
    "tracking",
]

_log = logging.getLogger(__name__)

T = TypeVar("T")

#: Modules the forkserver imports once, so each child starts in milliseconds (pyarrow and
#: pandas write every run folder: imported per child they cost more than a short run).
#: scipy's BLAS/LAPACK modules (the native kernel's linear algebra, vib.kernel) are loaded
#: here, before a child's memory limit: loading scipy's OpenBLAS under a small address-space
#: limit hangs in its thread start-up (tests/test_isolation.py's leaking-FMU case).
#: vib.model_exchange and vib.roles are imported by the run's modules only when a run needs
#: them (a model-exchange FMU, a role's error message): here every child has them at hand.
_PRELOAD = ["vib._forkserver_preload", "vib.simulation", "vib.fmu", "vib.model_exchange", "vib.roles",
            "pyarrow.parquet", "pandas",
            "scipy.linalg.cython_blas", "scipy.linalg.cython_lapack"]
#: How long a child that has sent its result may take to exit [s].
_EXIT_GRACE = 10.0
#: How often the parent looks at the shared tracker and at a cancel request [s].
_POLL = 0.1
#: Least time a child gets to start and load its FMUs before it is ready [s]
#: (``startup_timeout`` of :func:`run_isolated`).
STARTUP_TIMEOUT = 60.0
#: ``timeout="auto"``: a floor [s] for loading and short runs ...
AUTO_TIMEOUT_FLOOR = 600.0
#: ... plus this much [s] per component and communication step (see :func:`auto_timeout`).
AUTO_TIMEOUT_PER_STEP = 1e-2


class Tracker(ctypes.Structure):
    """Where the child is: the index of the component being called, and the time [s].

    Lives in shared memory (``multiprocessing.RawValue``); ``instance`` is -1 and ``time``
    NaN until the child sets them.
    """

    _fields_ = [("instance", ctypes.c_int64), ("time", ctypes.c_double)]


@dataclass(frozen=True, slots=True)
class IsolationContext:
    """What a function running under :func:`run_isolated` can use (see :func:`isolation_context`)."""

    tracker: Tracker
    _conn: Connection
    _feed: Connection | None = None

    def fed(self) -> Any:
        """The value the parent's ``feed`` sends (see :func:`run_isolated`); waits for it.

        A child whose parent gives up (the feed raised: the parent kills it) or is gone
        ends quietly here.
        """
        if self._feed is None:
            msg = "this isolated run has no feed (run_isolated(..., feed=...))"
            raise RuntimeError(msg)
        try:
            raw = self._feed.recv_bytes()
        except (EOFError, OSError):
            os._exit(1)
        return pickle.loads(raw)  # from our own parent

    def announce(self, index: int, name: str, fmu: str | Path) -> None:
        """Tell the parent which instance and FMU file the tracker's ``index`` means.

        Call it before calling into that component: the message is in the pipe once this
        returns, so it survives a crash of the child.
        """
        _send(self._conn, ("component", int(index), str(name), str(fmu)))

    def ready(self) -> None:
        """Start the run's timeout clock now (start-up and loading are done).

        A simulation does not need to call it: the parent also counts the child as ready
        once the tracker holds a time (the first communication point).
        """
        _send(self._conn, ("ready",))

    def propose_timeout(self, seconds: float) -> None:
        """The limit [s] to use when the caller asked for ``timeout="auto"`` (else ignored)."""
        _send(self._conn, ("timeout", float(seconds)))


_CONTEXT: IsolationContext | None = None


def isolation_context() -> IsolationContext | None:
    """The context of the isolated run this process is, or ``None`` in a normal process."""
    return _CONTEXT


def _send(conn: Connection, message: Any) -> None:
    """Send to the parent; if the parent is gone, end this child quietly (nobody listens)."""
    try:
        conn.send(message)
    except OSError:  # BrokenPipeError: the parent was killed or stopped waiting
        os._exit(1)


def _die_with_parent(temp_dir: str) -> None:
    """End this child, and remove its temporary folder, as soon as vib's process is gone.

    A ``kill -9`` of vib runs none of its clean-up; without this, a hung FMU's child would
    run on forever (the forkserver stays up while a child holds its pipe). A daemon thread
    waits on the sentinel that multiprocessing gives every child of its parent (it becomes
    readable when the parent ends) and then exits the process; FMU calls go through ctypes,
    which releases the GIL, so the thread also runs while an FMU spins in C. Under the
    "spawn" start method the kernel is asked as well (Linux ``PR_SET_PDEATHSIG``).
    """
    parent = multiprocessing.parent_process()
    if parent is not None:

        def watch() -> None:
            parent.join()  # returns when the parent's end of the sentinel closes
            shutil.rmtree(temp_dir, ignore_errors=True)
            os._exit(1)

        threading.Thread(target=watch, name="vib-parent-watch", daemon=True).start()
    if sys.platform.startswith("linux") and multiprocessing.get_start_method(allow_none=True) == "spawn":
        # a spawned child only (spawn sets its start method): a forked or forkserver child
        # has the watching thread, which removes the folder first; SIGKILL from the kernel
        # would leave it behind. No prctl (OSError, AttributeError): the thread suffices.
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG


def _light_process() -> bool:
    """True when forking this process is as safe as the forkserver and cheaper.

    A process that has imported neither numpy nor fmpy (so it has loaded no FMU and changed
    no working directory for one) and runs a single thread (``vib run``'s parent): forking it
    gives a child as clean as the forkserver's, without starting a second interpreter that
    imports vib's whole simulation tree before the first child can fork. Linux only.
    """
    return (
        sys.platform.startswith("linux")
        and "fork" in multiprocessing.get_all_start_methods()
        and not any(m in sys.modules for m in ("numpy", "fmpy"))
        and threading.active_count() == 1
    )


def _context(*, fork: bool = False) -> Any:
    """The forkserver context (children start in milliseconds), else spawn.

    ``fork=True``: plain fork when :func:`_light_process` allows it (see :func:`run_isolated`).
    """
    if fork and _light_process():
        return multiprocessing.get_context("fork")
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(_PRELOAD)
        return ctx
    return multiprocessing.get_context("spawn")


def _address_space() -> int | None:
    """The current virtual memory size of this process [bytes], if the OS tells."""
    try:
        with Path("/proc/self/status").open(encoding="ascii") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _limit_memory(limit_mb: int) -> None:
    import resource

    base = _address_space() or 0
    limit = base + limit_mb * (1 << 20)
    _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def _error_state(exc: BaseException) -> bytes:
    """The picklable part of an exception's attributes."""
    state = {}
    for key, value in vars(exc).items():
        try:
            pickle.dumps(value)
        except Exception:  # noqa: BLE001, S112 - drop what cannot cross the process boundary
            continue
        state[key] = value
    return pickle.dumps(state)


class _PipeHandler(logging.Handler):
    """Sends the child's log records to the parent, which logs them with its own config."""

    def __init__(self, conn: Connection) -> None:
        super().__init__()
        self.conn = conn

    def emit(self, record: logging.LogRecord) -> None:
        try:
            data = {
                k: v if v is None or isinstance(v, str | int | float | bool) else repr(v)
                for k, v in record.__dict__.items()
            }
            data["msg"] = record.getMessage()
            data["args"] = None
            if record.exc_info:
                data["exc_text"] = logging.Formatter().formatException(record.exc_info)
            data["exc_info"] = None
        except Exception:  # noqa: BLE001 - logging must never break the run
            self.handleError(record)
            return
        _send(self.conn, ("log", data))  # a gone parent ends the child, without a traceback


def _child_main(
    conn: Connection,
    tracker: Tracker,
    fn: Callable[..., Any],
    args: tuple[Any, ...],
    kwargs: dict[str, Any],
    memory_limit_mb: int | None,
    environ: dict[str, str],
    log_level: int,
    temp_dir: str,
    umask: int,
    preload: tuple[str, ...] = (),
    feed: Connection | None = None,
) -> None:
    global _CONTEXT  # one isolated run per child process
    os.umask(umask)  # the caller's, not the forkserver's of when it started
    # Ctrl-C goes to the whole process group: the parent decides, and kills this child
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # a child forked from vib's process has its SIGTERM handler (vib.cli): the default here
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent(temp_dir)
    os.environ.clear()
    os.environ.update(environ)
    # everything the run extracts goes below a folder the parent removes, even after a crash
    os.environ["TMPDIR"] = temp_dir
    tempfile.tempdir = temp_dir
    root = logging.getLogger()
    for handler in list(root.handlers):
        root.removeHandler(handler)
    root.addHandler(_PipeHandler(conn))
    root.setLevel(log_level)
    _CONTEXT = IsolationContext(tracker, conn, feed)
    try:
        for module in preload:  # a forked child: what the forkserver would have mapped already
            importlib.import_module(module)
        if memory_limit_mb is not None:
            _limit_memory(memory_limit_mb)
        _send(conn, ("started",))
        result = fn(*args, **kwargs)
        try:
            payload = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as e:  # noqa: BLE001
            error = TypeError(f"the result of {_name(fn)} cannot be pickled: {e}")
            _send(conn, ("exception", pickle.dumps(error), "TypeError", str(error), ""))
            return
        try:
            conn.send_bytes(b"R" + payload)
        except OSError:
            os._exit(1)
    except MemoryError:
        _send(conn, ("memory", traceback.format_exc()))
    except VibError as e:
        cls = type(e)
        _send(conn, ("vib_error", cls.__module__, cls.__qualname__, str(e), _error_state(e), traceback.format_exc()))
    except BaseException as e:  # noqa: BLE001 - report everything, including SystemExit
        text = traceback.format_exc()
        blob: bytes | None = None
        if isinstance(e, Exception):  # never re-raise SystemExit/KeyboardInterrupt in the parent
            try:
                blob = pickle.dumps(e)
                pickle.loads(blob)  # our own bytes
            except Exception:  # noqa: BLE001
                blob = None
        _send(conn, ("exception", blob, type(e).__qualname__, str(e), text))
    finally:
        conn.close()


def _name(fn: Callable[..., Any]) -> str:
    return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"


def _rebuild_vib_error(module: str, qualname: str, message: str, state: bytes, text: str) -> BaseException:
    try:
        cls: Any = importlib.import_module(module)
        for part in qualname.split("."):
            cls = getattr(cls, part)
        if not (isinstance(cls, type) and issubclass(cls, VibError)):
            raise TypeError(qualname)  # noqa: TRY301
        exc = cls.__new__(cls)
        exc.args = (message,)
        exc.__dict__.update(pickle.loads(state))  # from our own child
    except Exception:  # noqa: BLE001 - the class cannot be rebuilt: keep the message
        exc = VibError(message)
    exc.add_note(f"raised in an isolated child process:\n{text}")
    return exc


@dataclass
class _Outcome:
    kind: str  # "result", "raise", "memory"
    value: Any = None


class _Run:
    """The parent's side of one isolated run."""

    def __init__(self, fn: Callable[..., Any], timeout: float | None, memory_limit_mb: int | None,
                 *, auto: bool = False) -> None:  # fmt: skip
        self.fn = fn
        self.timeout = timeout  # the limit from the ready point on; None: no limit
        self.auto = auto  # timeout="auto": the child may propose the limit
        self.memory_limit_mb = memory_limit_mb
        self.components: dict[int, tuple[str, str]] = {}
        self.outcome: _Outcome | None = None
        self.started = False  # the child is running fn
        self.ready = False  # the child said so (IsolationContext.ready)

    def handle(self, conn: Connection) -> bool:
        """Read one message; False at end of stream."""
        try:
            raw = conn.recv_bytes()
        except (EOFError, OSError):
            return False
        if raw[:1] == b"R":
            self.outcome = _Outcome("result", pickle.loads(raw[1:]))  # our child
            return True
        msg = pickle.loads(raw)  # our child
        kind = msg[0]
        if kind == "component":
            self.components[msg[1]] = (msg[2], msg[3])
        elif kind == "started":
            self.started = True
        elif kind == "ready":
            self.ready = True
        elif kind == "timeout":
            if self.auto and msg[1] > 0 and math.isfinite(msg[1]):
                self.timeout = float(msg[1])
        elif kind == "log":
            record = logging.makeLogRecord(msg[1])
            logger = logging.getLogger(record.name)
            if logger.isEnabledFor(record.levelno):
                logger.handle(record)
        elif kind == "vib_error":
            self.outcome = _Outcome("raise", _rebuild_vib_error(*msg[1:]))
        elif kind == "memory":
            self.outcome = _Outcome("memory", msg[1])
        elif kind == "exception":
            blob, type_name, message, text = msg[1:]
            exc: BaseException
            if blob is not None:
                exc = pickle.loads(blob)  # our child
            else:
                exc = RuntimeError(f"{type_name}: {message}")
            if text:
                exc.add_note(f"raised in an isolated child process:\n{text}")
            self.outcome = _Outcome("raise", exc)
        return True

    def where(self, tracker: Tracker) -> tuple[str | None, str | None, float | None]:
        """(instance, FMU file name, time) from the tracker and the announced components."""
        index = int(tracker.instance)
        t = float(tracker.time)
        instance = fmu = None
        if index in self.components:
            instance, path = self.components[index]
            fmu = Path(path).name
        elif index >= 0:
            instance = f"#{index}"
        if index < 0 and math.isnan(t):
            return instance, fmu, None
        return instance, fmu, t


def new_tracker() -> Tracker:
    """A tracker in shared memory (instance -1, time NaN) for :func:`run_isolated`."""
    return _new_tracker(_context())


def _new_tracker(ctx: Any) -> Tracker:
    tracker = ctx.RawValue(Tracker)
    tracker.instance = -1
    tracker.time = math.nan
    return tracker  # type: ignore[no-any-return]


def auto_timeout(n_steps: int, n_components: int) -> float:
    """The default limit of a run (``timeout="auto"``) [s], from its grid.

    ``AUTO_TIMEOUT_FLOOR + AUTO_TIMEOUT_PER_STEP * n_steps * max(1, n_components)``: 600 s
    plus 10 ms per component and communication step. Measured on a loaded 2-core machine,
    the reference FMUs take 3 to 20 microseconds per component and step with the native
    kernel and 170 to 510 with the Python engine (algebraic loops included): an honest run
    finishes in well under 1/20 of the limit, only a hung or pathological FMU reaches it.
    Give an explicit timeout for FMUs that are slower by design.
    """
    return AUTO_TIMEOUT_FLOOR + AUTO_TIMEOUT_PER_STEP * max(0, n_steps) * max(1, n_components)


def run_isolated(
    fn: Callable[..., T],
    /,
    *args: Any,
    timeout: float | str | None = None,
    memory_limit_mb: int | None = None,
    progress_tracker: Tracker | None = None,
    startup_timeout: float = STARTUP_TIMEOUT,
    cancel: threading.Event | None = None,
    fork: bool = False,
    feed: Callable[[Callable[[Any], None]], None] | None = None,
    **kwargs: Any,
) -> T:
    """Run ``fn(*args, **kwargs)`` in a child process and return its result.

    Parameters
    ----------
    fn
        A module-level (picklable) function.
    *args, **kwargs
        Its picklable arguments.
    timeout
        Wall-clock limit [s] of the run, counted from the moment the child is **ready**:
        its tracker holds a time (the first communication point of a simulation: FMUs
        loaded and instantiated) or ``fn`` called :meth:`IsolationContext.ready`. Until
        then, start-up and loading get ``max(timeout, startup_timeout)``, counted from the
        start of the process, so that a loaded machine cannot eat the run's own time.
        ``"auto"``: the limit ``fn`` proposes (:meth:`IsolationContext.propose_timeout`,
        e.g. :func:`auto_timeout` of its grid), ``AUTO_TIMEOUT_FLOOR`` if it proposes none.
        ``None``: no limit at all.
    memory_limit_mb
        Allowed growth of the child's address space [MB] once ``fn`` starts; ``None``: no
        limit. Linux/Unix only (``RLIMIT_AS``).
    progress_tracker
        A shared tracker from :func:`new_tracker` to use instead of a private one, so that
        the caller can read the child's simulated time while it runs (progress display).
    startup_timeout
        Least time [s] for start-up and loading (see ``timeout``).
    cancel
        An event another thread sets to stop the run: the child is killed and
        ``KeyboardInterrupt`` is raised (an interrupted study stops its runs with it).
    fork
        Fork the child from this process, when it is light (has imported neither numpy nor
        fmpy and runs one thread; Linux), instead of from the forkserver: for a single run
        (``vib run``) this saves starting a second interpreter that imports vib's whole
        simulation tree. The child then imports what ``fn`` needs itself; under a memory
        limit it first imports the forkserver's preload modules, so that the limit caps the
        same growth as in a forkserver child. Otherwise (a heavy process) the forkserver.
    feed
        Work of this process to do while the child starts: once the child runs,
        ``feed(send)`` is called here, and ``send(value)`` (once) passes the picklable
        ``value`` to the child, where :meth:`IsolationContext.fed` returns it; ``feed`` may
        go on working after sending. ``vib run`` validates the manifest here while its
        child imports the simulation (two cores). If ``feed`` raises, or returns without
        sending, the child is killed and the exception (a ``RuntimeError`` for the latter)
        is raised here.

    Returns
    -------
    The (picklable) result of ``fn``.

    Raises
    ------
    RunTimeoutError
        The limit passed; the child was killed.
    FMUCrashError
        The child died from a signal or exited without a result.
    MemoryLimitError
        ``MemoryError`` in the child under ``memory_limit_mb``.
    VibError
        Any VibError the child raised, as the same type and message.
    KeyboardInterrupt
        ``cancel`` was set (or Ctrl-C in this process); the child was killed.
    ValueError
        A non-positive ``timeout``, ``startup_timeout`` or ``memory_limit_mb``.
    """
    auto = timeout == "auto"
    limit: float | None
    if auto:
        limit = AUTO_TIMEOUT_FLOOR
    elif timeout is None:
        limit = None
    elif isinstance(timeout, int | float) and not isinstance(timeout, bool) and timeout > 0 and math.isfinite(timeout):
        limit = float(timeout)
    else:
        msg = f"timeout must be a positive number of seconds, 'auto' or None (got {timeout!r})"
        raise ValueError(msg)
    if not startup_timeout > 0:
        msg = f"startup_timeout must be a positive number of seconds (got {startup_timeout!r})"
        raise ValueError(msg)
    if memory_limit_mb is not None and not memory_limit_mb > 0:
        msg = f"memory_limit_mb must be a positive number of megabytes (got {memory_limit_mb!r})"
        raise ValueError(msg)
    ctx = _context(fork=fork)
    forked = ctx.get_start_method() == "fork"
    preload = tuple(_PRELOAD[1:]) if forked and memory_limit_mb is not None else ()
    tracker = progress_tracker if progress_tracker is not None else _new_tracker(ctx)
    receiver, sender = ctx.Pipe(duplex=False)
    feed_in, feed_out = ctx.Pipe(duplex=False) if feed is not None else (None, None)
    run = _Run(fn, limit, memory_limit_mb, auto=auto)
    temp_dir = tempfile.mkdtemp(prefix="vib-isolated-")
    process = ctx.Process(
        target=_child_main,
        args=(
            sender, tracker, fn, args, kwargs, memory_limit_mb, dict(os.environ),
            logging.getLogger().getEffectiveLevel(), temp_dir, current_umask(), preload, feed_in,
        ),
        name=f"vib-isolated-{getattr(fn, '__name__', 'run')}",
        daemon=True,
    )
    try:
        try:
            process.start()
        finally:
            sender.close()
            if feed_in is not None:
                feed_in.close()
    except BaseException:
        shutil.rmtree(temp_dir, ignore_errors=True)
        if feed_out is not None:
            feed_out.close()
        raise
    started = _time.monotonic()
    ready_at: float | None = None
    killed: float | None = None  # the limit that killed the child
    cancelled = False
    feeding: threading.Thread | None = None
    try:
        if feed is not None:
            assert feed_out is not None
            feeding = _feed_child(feed, feed_out)
        while run.outcome is None:
            now = _time.monotonic()
            if ready_at is None and (run.ready or not math.isnan(float(tracker.time))):
                ready_at = now  # the run's own clock starts
            if ready_at is None:
                budget = None if run.timeout is None else max(run.timeout, startup_timeout)
                deadline = None if budget is None else started + budget
            else:
                budget = run.timeout
                deadline = None if budget is None else ready_at + budget
            if cancel is not None and cancel.is_set():
                process.kill()
                cancelled = True
                break
            if deadline is not None and now >= deadline:
                process.kill()
                killed = budget
                break
            pause = _POLL if deadline is None else min(_POLL, deadline - now)
            ready = wait([receiver, process.sentinel], max(pause, 0.0))
            if receiver in ready:
                if not run.handle(receiver):
                    break  # end of stream: the child has exited or is exiting
            elif process.sentinel in ready:
                break
        # the child may be gone: read what it managed to send
        while run.outcome is None and killed is None and not cancelled and receiver.poll(0) and run.handle(receiver):
            pass
        process.join(_EXIT_GRACE)
        if process.is_alive():
            _log.warning("isolated child %s did not exit in time; killing it", process.name)
            process.kill()
            process.join()
    finally:  # also on KeyboardInterrupt / SIGTERM in this process: never leave the child
        if process.is_alive():
            process.kill()
            process.join()
        if feed_out is not None:
            feed_out.close()  # a send still blocked on the pipe ends (the child is gone)
        if feeding is not None:
            feeding.join(_EXIT_GRACE)  # a daemon thread: never holds this process up
        receiver.close()
        exitcode = process.exitcode
        process.close()
        shutil.rmtree(temp_dir, ignore_errors=True)
    if cancelled:
        raise KeyboardInterrupt
    result: T = _conclude(run, tracker, killed, exitcode)  # fn's value, unpickled
    return result


def _feed_child(feed: Callable[[Callable[[Any], None]], None], out: Connection) -> threading.Thread:
    """Call ``feed(send)`` (see :func:`run_isolated`); the value goes to the child from a thread.

    The value may be larger than the pipe holds: a thread writes it while the child reads
    it, so that this process is free to go on (with ``feed``, then the run's messages).
    Returns that thread.
    """
    threads: list[threading.Thread] = []

    def send(value: Any) -> None:
        if threads:
            msg = "an isolated run's feed sent twice"
            raise RuntimeError(msg)
        payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)

        def write() -> None:
            with contextlib.suppress(OSError):  # the child died or was killed meanwhile
                out.send_bytes(payload)

        thread = threading.Thread(target=write, name="vib-isolated-feed", daemon=True)
        thread.start()
        threads.append(thread)

    feed(send)
    if not threads:
        msg = f"the feed {getattr(feed, '__qualname__', feed)!r} of an isolated run returned without sending"
        raise RuntimeError(msg)
    return threads[0]


def _conclude(run: _Run, tracker: Tracker, killed: float | None, exitcode: int | None) -> Any:
    instance, fmu, t = run.where(tracker)
    what = f"isolated run of {_name(run.fn)}"
    if killed is not None:
        raise RunTimeoutError(killed, t, instance=instance, fmu=fmu, what=what)
    outcome = run.outcome
    if outcome is None:
        hints = []
        if instance is None and run.components:
            hints.append("the run's FMUs: " + ", ".join(
                f"{name} ({Path(path).name})" for _, (name, path) in sorted(run.components.items())
            ))  # fmt: skip
        if exitcode == -signal.SIGKILL:
            hints.append("SIGKILL usually means the out-of-memory killer or an operator's kill")
        if run.memory_limit_mb is not None:
            hints.append(f"a memory limit of {run.memory_limit_mb} MB was in force")
        hint = "; ".join(hints) or None
        if exitcode is not None and exitcode < 0:
            raise FMUCrashError(instance, fmu, signal=-exitcode, time=t, what=what, detail=hint)
        raise FMUCrashError(instance, fmu, exit_code=exitcode, time=t, what=what, detail=hint)
    if outcome.kind == "result":
        return outcome.value
    if outcome.kind == "memory":
        note = f"raised in an isolated child process:\n{outcome.value}"
        if run.memory_limit_mb is None:
            plain = MemoryError(f"{what} ran out of memory")
            plain.add_note(note)
            raise plain
        err = MemoryLimitError(run.memory_limit_mb, t, instance=instance, fmu=fmu, what=what)
        err.add_note(note)
        raise err
    exc = outcome.value
    if run.memory_limit_mb is not None and _looks_like_no_memory(exc):
        # e.g. the FMU's library cannot be mapped: "failed to map segment from shared object"
        err = MemoryLimitError(run.memory_limit_mb, t, instance=instance, fmu=fmu, what=what,
                               detail=f"{exc}; raise --memory-limit")  # fmt: skip
        raise err from exc
    raise exc


def _looks_like_no_memory(exc: BaseException) -> bool:
    """A loader's or allocator's out-of-memory error (an FMU's own error status is left as it is)."""
    if isinstance(exc, FMUCallError):
        return False
    text = str(exc).lower()
    return any(s in text for s in ("failed to map segment", "cannot allocate memory", "std::bad_alloc",
                                   "cannot map zero-fill pages"))  # fmt: skip


# ---------------------------------------------------------------------------------------
# One simulation


class _TrackingFactory:
    """Creates each component after telling the parent its index, name and FMU file.

    With ``keep=False`` (the native engine, which does not update the tracker) the index is
    cleared once the component exists, so that a later crash is not blamed on it.
    """

    def __init__(self, context: IsolationContext, inner: Callable[..., Any] | None, *, keep: bool = True) -> None:
        self.context = context
        self.inner = inner
        self.keep = keep
        self.count = 0

    def __call__(self, plan: ComponentPlan, exchanges: Any) -> Any:
        index = self.count  # the master creates components in the order of wired.components
        self.count += 1
        self.context.announce(index, plan.name, plan.info.path)
        self.context.tracker.instance = index
        if self.inner is not None:
            component = self.inner(plan, exchanges)
        else:
            # lazy: vib.isolation (vib check, vib.cluster import it) stays free of numpy/fmpy; children preload them
            from vib.stepping import FMUFactory  # co-simulation or model exchange per the plan

            component = FMUFactory()(plan, exchanges)
        if not self.keep:
            self.context.tracker.instance = -1
        return component


def tracking(factory: Callable[..., Any] | None = None, *, engine: str = "auto") -> dict[str, Any]:
    """Keyword arguments for :func:`vib.simulation.simulate` that name a crashing FMU.

    Inside :func:`run_isolated`, ``simulate(arch, profile, **tracking())`` announces each
    component to the parent and passes the shared :class:`Tracker`, so that a crash reads
    ``FMU <instance> (<file>) crashed with signal 11 (SIGSEGV) near t=<time> s``. Both
    engines keep the tracker up to date: the Python master sets its fields, the native kernel
    writes them from C before every FMU call. In a normal process it returns
    ``{"factory": factory}`` (or ``{}``) and changes nothing.

    Parameters
    ----------
    factory
        A component factory to wrap (default: FMU instances).
    engine
        The engine the caller asks :func:`vib.simulation.simulate` for.
    """
    context = isolation_context()
    if context is None:
        return {} if factory is None else {"factory": factory}
    del engine  # both engines update the shared tracker
    return {"factory": _TrackingFactory(context, factory), "tracker": context.tracker}


def grid_steps(arch: Architecture, profile: Any, start: float | None = None, stop: float | None = None,
               step: float | None = None) -> int | None:  # fmt: skip
    """The number of communication steps of a run, by the rule of :func:`vib.stepping.make_grid`.

    ``None`` when the grid is incomplete or invalid (the simulation will say why).
    """
    g = arch.grid
    t0 = start if start is not None else g.start if g.start is not None else getattr(profile, "start", None)
    te = stop if stop is not None else g.stop if g.stop is not None else getattr(profile, "stop", None)
    h = step if step is not None else g.step
    try:
        n = (float(te) - float(t0)) / float(h)  # type: ignore[arg-type]
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return None
    if not (math.isfinite(n) and n >= 1):
        return None
    return round(n)


def propose_grid_timeout(arch: Architecture, profile: Any, start: float | None = None,
                         stop: float | None = None, step: float | None = None) -> None:  # fmt: skip
    """In an isolated child: propose :func:`auto_timeout` of this run's grid to the parent.

    The parent uses it when the run was started with ``timeout="auto"``; outside an
    isolated run it does nothing.
    """
    context = isolation_context()
    if context is None:
        return
    n = grid_steps(arch, profile, start, stop, step)
    if n is not None:
        seconds = auto_timeout(n, len(arch.components))
        if math.isfinite(seconds):
            context.propose_timeout(seconds)


def _simulate_child(
    manifest: str | Path | Architecture,
    profile: str | Path | None,
    kwargs: dict[str, Any],
) -> RunResult:
    # lazy: vib.isolation (vib check, vib.cluster import it) stays free of numpy/fmpy; children preload them
    from vib.manifest import Architecture, load_architecture
    from vib.profile import load_profile
    from vib.simulation import simulate

    arch = manifest if isinstance(manifest, Architecture) else load_architecture(manifest)
    source = profile if profile is not None else arch.profile
    prof = load_profile(source) if source is not None else None  # loaded once, also for simulate
    propose_grid_timeout(arch, prof, kwargs.get("start"), kwargs.get("stop"), kwargs.get("step"))
    extra = tracking(kwargs.pop("factory", None), engine=str(kwargs.get("engine", "auto")))
    return simulate(arch, prof, **extra, **kwargs)


def simulate_isolated(
    manifest_path: str | Path | Architecture,
    profile_path: str | Path | None = None,
    *,
    timeout: float | str | None = None,
    memory_limit_mb: int | None = None,
    **simulate_kwargs: Any,
) -> RunResult:
    """:func:`vib.simulation.simulate` in a child process (see :func:`run_isolated`).

    Parameters
    ----------
    manifest_path
        The architecture manifest (or an :class:`~vib.manifest.Architecture`).
    profile_path
        A profile file instead of the manifest's.
    timeout, memory_limit_mb
        As for :func:`run_isolated`.
    **simulate_kwargs
        Passed on to :func:`vib.simulation.simulate` (``start``, ``stop``, ``step``, ...);
        they must be picklable.

    Returns
    -------
    RunResult
        The run's result, with provenance.

    Raises
    ------
    FMUCrashError
        ``FMU <instance> (<file>) crashed with signal 11 (SIGSEGV) near t=<time> s``.
    RunTimeoutError, MemoryLimitError
        The run exceeded its limits.
    VibError
        Whatever the run raised (ManifestError, FMUCallError, NonFiniteValueError, ...).
    """
    return run_isolated(
        _simulate_child,
        manifest_path,
        profile_path,
        dict(simulate_kwargs),
        timeout=timeout,
        memory_limit_mb=memory_limit_mb,
    )

