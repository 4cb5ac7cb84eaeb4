"""The numba switch.

Set the environment variable ``INERTER_NO_JIT=1`` (or numba's own
``NUMBA_DISABLE_JIT=1``) before importing :mod:`inerter` to run every kernel as plain
Python: slow, but steppable in a debugger and visible to coverage. The compiled and the
plain paths run the very same source.
"""
from __future__ import annotations

import os

__all__ = ["JIT_ENABLED", "KERNELS", "borrow", "cache_is_warm", "njit", "prange"]

JIT_ENABLED = os.environ.get("INERTER_NO_JIT", "0") in ("", "0") and os.environ.get(
    "NUMBA_DISABLE_JIT", "0"
) in ("", "0")

if JIT_ENABLED:
    import numba as _numba

    prange = _numba.prange

    def njit(*args, linked=False, **kwargs):
        """``numba.njit`` with ``cache=True`` and ``fastmath`` off (events need IEEE).

        ``linked=True`` marks a function that only other kernels call (never Python
        in a hot path): its library gets one of numba's two module pipelines, not both
        (:func:`_optimise_once`).  ``linked="body"`` marks a ``parallel=True`` kernel
        whose loop body (and numba's wrapper around it) is treated so, the kernel
        itself compiled as numba does."""
        kwargs.setdefault("cache", True)
        if linked and _Compilers is not None:
            kwargs.setdefault("pipeline_class", _Compilers[linked == "body"])
        return _numba.njit(*args, **kwargs)

    def _optimise_once():
        """Compile the engine's inner kernels with one LLVM module pipeline, not two.

        numba finalises every function's library by linking in its callees' libraries
        and running LLVM's O3 module pipeline over the whole twice: once "cheap" (no
        SLP vectoriser: the inlining that reference-count pruning needs), then in full
        (with it), then machine code.  So a kernel ``k`` levels down a call chain is
        optimised ``2k`` times, and the exact kernel's chain (``run_exact`` ->
        ``segment_body`` -> ``_run`` -> ``interval`` -> ``resolve`` -> ``slot`` -> ...) spent most of its
        first compile there.  A function compiled with ``njit(linked=True)`` gets the
        first pipeline only, and so do the loop body and its wrapper of a
        ``parallel=True`` kernel marked ``linked="body"`` (each a library of its own,
        linked into the kernel: two more levels); everything else, every numba
        function of a user's own included, is compiled exactly as numba does.

        Which copy of a callee runs depends on the process.  The process that compiles
        a chain calls each callee LLVM did not inline in the callee's own library (MCJIT
        resolves the copies a caller links in to the definition loaded first), so there
        a marked callee runs its cheaply optimised code; a process that loads the chain
        from numba's cache runs the copies embedded in the entry's own object code, which
        went through the entry's full pipeline.  Every later run is a cached one, so the
        mark costs nothing there: ``benchmarks/ab_results.py`` in a warm process, against
        the build with ``_run`` and ``_block`` unmarked, times the single exact rig run at 0.74 of the time, the lanes'
        batch 0.95, a sweep chunk 1.01, a passive quarter car 0.94 and a skyhook ride
        0.97; in the compiling process the lanes' batch is 1.5x slower (no SLP
        vectoriser in ``_block``), which a first run pays once.  The mark goes on every
        inner kernel; the kernels Python calls are left as numba compiles them.  With
        ``fastmath`` off LLVM keeps IEEE semantics, so the results are the same bits
        (``ab_results`` compares every array).  Where numba's internals differ from these
        (another version), nothing is changed.
        """
        from numba.core import codegen, compiler, compiler_machinery, typed_passes

        lib = getattr(codegen, "CPUCodeLibrary", None)
        full = getattr(lib, "_optimize_final_module", None)
        if full is None or not hasattr(compiler, "DefaultPassBuilder") or not all(
                hasattr(typed_passes, n) for n in ("AnnotateTypes", "NativeParforLowering")):
            return None  # pragma: no cover - another numba
        in_body = [0]  # > 0 while a kernel marked linked="body" is lowered

        def is_linked(library):
            if getattr(library, "_inerter_linked", False):
                return True
            name = library.name
            return in_body[0] > 0 and (name == "parallelgufuncwrapper"
                                       or name.startswith("__numba_parfor_gufunc_"))

        if getattr(lib, "_inerter_full", None) is None:
            def optimise(self):
                if not is_linked(self):
                    return full(self)
                cg = self._codegen
                try:
                    mpm, mpb = cg._module_pass_manager(
                        loop_vectorize=cg._loopvect, slp_vectorize=False,
                        opt=cg._opt_level, cost="cheap")
                except (AttributeError, TypeError):  # pragma: no cover - another numba
                    return full(self)
                mpm.run(self._final_module, mpb)

            lib._inerter_full = full
            lib._optimize_final_module = optimise

        @compiler_machinery.register_pass(mutates_CFG=False, analysis_only=True)
        class InerterMarkLinked(compiler_machinery.AnalysisPass):
            _name = "inerter_mark_linked"

            def __init__(self):
                compiler_machinery.AnalysisPass.__init__(self)

            def run_pass(self, state):
                if state.library is None:  # (as numba's lowering would create it)
                    state.library = state.targetctx.codegen().create_library(
                        state.func_id.func_qualname)
                    state.library.enable_object_caching()
                state.library._inerter_linked = True
                return False

        @compiler_machinery.register_pass(mutates_CFG=True, analysis_only=False)
        class InerterBodyLinked(typed_passes.NativeParforLowering):
            _name = "inerter_native_parfor_lowering"

            def run_pass(self, state):
                in_body[0] += 1
                try:
                    return super().run_pass(state)
                finally:
                    in_body[0] -= 1

        def compiler_for(edit):
            """numba's nopython pipeline, edited by ``edit(pass_manager)``."""
            class Compiler(compiler.CompilerBase):
                def define_pipelines(self):
                    if self.state.flags.force_pyobject:  # pragma: no cover - never here
                        return [compiler.DefaultPassBuilder.define_objectmode_pipeline(
                            self.state)]
                    pm = compiler.DefaultPassBuilder.define_nopython_pipeline(self.state)
                    edit(pm)
                    pm.finalize()
                    return [pm]

            return Compiler

        def mark_library(pm):
            pm.add_pass_after(InerterMarkLinked, typed_passes.AnnotateTypes)

        def mark_loop_body(pm):
            pm.passes = [(InerterBodyLinked, what)
                         if cls is typed_passes.NativeParforLowering else (cls, what)
                         for cls, what in pm.passes]

        return compiler_for(mark_library), compiler_for(mark_loop_body)

    _Compilers = _optimise_once()

    def _serialise_cache_files():
        """Make numba's on-disk cache safe for several processes compiling at once.

        ``IndexDataCacheFile.save`` reads a function's index, picks a data file name,
        writes the index, then the data, with no lock.  Two processes saving different
        signatures of one function at the same moment (the warm-up's two processes, the
        test suite's workers, a Dask cluster's) can both pick ``.1.nbc``: the index ends
        up naming one signature and the file holding the other's code, and every later
        process that loads that entry (a callee, linked into its caller's kernel) runs
        code compiled for other argument types -- a segfault (numba issues #4807,
        #10128).  Here a save holds an exclusive ``flock`` on the cache folder's lock
        file from reading the index to writing the data, and a load a shared one, so an
        index and its data files are always each other's.  Where ``fcntl`` (POSIX) or the
        lock file is not available, numba's own behaviour is kept.
        """
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            return
        import contextlib

        from numba.core import caching

        cls = caching.IndexDataCacheFile
        if getattr(cls, "_inerter_unlocked", None) is not None:
            return  # (already done: a reload of this module)
        save, load = cls.save, cls.load

        @contextlib.contextmanager
        def locked(self, how):
            try:
                fd = os.open(os.path.join(self._cache_path, "inerter-cache.lock"),
                             os.O_RDWR | os.O_CREAT, 0o666)
            except OSError:  # a read-only cache folder: nothing is written there
                yield
                return
            try:
                fcntl.flock(fd, how)
                yield
            finally:
                os.close(fd)  # (releases the lock)

        def locked_save(self, key, data):
            with locked(self, fcntl.LOCK_EX):
                return save(self, key, data)

        def locked_load(self, key):
            with locked(self, fcntl.LOCK_SH):
                return load(self, key)

        cls._inerter_unlocked = (save, load)
        cls.save = locked_save
        cls.load = locked_load

    _serialise_cache_files()

    from numba.core import cgutils as _cgutils
    from numba.core.extending import intrinsic as _intrinsic

    @_intrinsic
    def borrow(typingctx, arr):
        """A view of ``arr`` that holds no reference (its meminfo is null), so passing it
        on costs no reference counting -- numba counts every array argument, and a
        tuple argument member by member, with an atomic increment and decrement.  The
        caller must keep ``arr`` itself alive (used) for as long as the view is."""
        if not isinstance(arr, _numba.types.Array):
            return None

        def codegen(context, builder, sig, args):
            src = context.make_array(arr)(context, builder, args[0])
            dst = context.make_array(arr)(context, builder)
            for name in ("nitems", "itemsize", "data", "shape", "strides"):
                setattr(dst, name, getattr(src, name))
            dst.meminfo = _cgutils.get_null_value(dst.meminfo.type)
            dst.parent = _cgutils.get_null_value(dst.parent.type)
            return dst._getvalue()

        return arr(arr), codegen

else:  # pragma: no cover - exercised in a subprocess test
    prange = range

    def borrow(arr):
        """Identity (plain Python counts references itself)."""
        return arr

    def njit(*args, linked=False, **kwargs):
        """Identity decorator: the kernels run as plain Python."""
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]

        def wrap(f):
            return f

        return wrap


#: the engine's kernels by name: (package folder, module whose cache marks it compiled,
#: and the function where the module's cache holds several of them).  A run, passive or
#: under a compiled law, goes through the compiled control loop (a passive run has no
#: law), so "exact" and "exact-control" are one kernel, and so are "rk" and "control"
#: (both names kept for the callers that name them)
KERNELS = {"exact": ("", "_laws", "run_exact"), "rk": ("", "_laws", "run_rk"),
           "lanes": ("_exact", "lanes", ""), "control": ("", "_laws", "run_rk"),
           "batch": ("", "_laws", "run_rk_batch"),
           "exact-control": ("", "_laws", "run_exact"),
           "exact-batch": ("", "_laws", "run_exact_batch"),
           "models": ("..", "mrmodels", "_hysteretic")}


def cache_is_warm(kernel: str = "exact") -> bool:
    """Whether numba's cache holds the engine's compiled ``kernel`` (:data:`KERNELS`:
    the single-run exact kernel and the Runge-Kutta one, each the compiled control loop
    of passive runs and compiled laws alike, the batch of runs on each, the batched
    lanes, the MR-damper models' loop of :mod:`inerter.mrmodels`): where it does not,
    its first run compiles it (up to a minute on a small machine).  True without the
    JIT."""
    if not JIT_ENABLED:
        return True
    from pathlib import Path

    folder, module, function = KERNELS[kernel]
    stem = f"{module}.{function}-*" if function else f"{module}.*"
    here = (Path(__file__).resolve().parent / folder).resolve()
    places = [here / "__pycache__"]
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        places = [Path(env)]
    places.append(Path.home() / ".cache" / "numba")
    for k, place in enumerate(places):
        # beside the source: __pycache__/<module>.<function>-<line>.*.nbi; in a cache
        # folder numba names each source folder <folder>_<hash>/
        pattern = (f"{stem}.nbi" if k == 0 and not env else f"{here.name}_*/{stem}.nbi")
        try:
            if place.is_dir() and next(place.rglob(pattern), None) is not None:
                return True
        except OSError:  # pragma: no cover - an unreadable cache is a cold one
            continue
    return False

