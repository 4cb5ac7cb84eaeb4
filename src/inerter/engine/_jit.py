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
        in a hot path): its library is LLVM IR that its callers link in, compiled to
        machine code only if Python calls it (:func:`_defer_machine_code`), and then
        with one of numba's two module pipelines, not both (:func:`_optimise_once`).
        Such a kernel should not ``print``, enter object mode or raise an exception
        built from runtime values: those read the function's numba environment, which
        is set only for the code Python calls (numba reports "missing Environment").
        ``linked="body"`` marks a ``parallel=True`` kernel whose loop body (and numba's
        two wrappers around it) are IR the kernel's own module links in, with no module
        pipeline or machine code of their own (:func:`_defer_machine_code`), the kernel
        itself compiled as numba does."""
        kwargs.setdefault("cache", True)
        if linked is True and args and not callable(args[0]):
            linked = False  # (explicit signatures: numba then refuses to compile more, and
            # a deferred entry is reached only through compile -- so compiled as usual)
        if linked and _Compilers is not None:
            kwargs.setdefault("pipeline_class", _Compilers[linked == "body"])
        return _numba.njit(*args, **kwargs)

    _IN_BODY = [0]  # > 0 while a kernel marked linked="body" is lowered

    def _is_body_library(library):
        """Whether ``library`` is the loop body of a ``linked="body"`` kernel being
        lowered, or one of numba's wrappers around it (the gufunc, its ufunc wrapper, the
        parallel launcher)."""
        name = library.name
        return _IN_BODY[0] > 0 and (
            name == "parallelgufuncwrapper" or name.startswith("__numba_parfor_gufunc_")
            or name.startswith("<numba.np.ufunc.wrappers._GufuncWrapper object"))

    def _optimise_once():
        """Compile the engine's inner kernels with one LLVM module pipeline, not two.

        numba finalises every function's library by linking in its callees' libraries
        and running LLVM's O3 module pipeline over the whole twice: once "cheap" (no
        SLP vectoriser: the inlining that reference-count pruning needs), then in full
        (with it), then machine code.  So a kernel ``k`` levels down a call chain is
        optimised ``2k`` times, and the exact kernel's chain (``run_exact`` ->
        ``segment_body`` -> ``_run`` -> ``interval`` -> ``resolve`` -> ``slot`` -> ...)
        spent most of its first compile there.  A function compiled with
        ``njit(linked=True)`` gets the first pipeline only (the loop body and the
        wrappers of a ``parallel=True`` kernel marked ``linked="body"``, each a library
        of its own linked into the kernel, get none: :func:`_defer_machine_code`); everything else,
        every numba function of a user's own included, is compiled exactly as numba
        does.

        A marked library is then not optimised or compiled to machine code at all
        until Python itself calls its function (:func:`_defer_machine_code`): its
        callers link its IR in, and the entry's own pipelines and machine code are
        what runs, in every process.  Before that deferral the compiling process called
        each callee LLVM did not inline in the callee's own library (MCJIT resolves the
        copies a caller links in to the definition loaded first), and a process that
        loads the chain from numba's cache ran the copies embedded in the entry's own
        object code.  ``benchmarks/ab_results.py`` in a warm process, against the build
        with ``_run`` and ``_block`` unmarked, timed the single exact rig run at 0.74 of
        the time, the lanes' batch 0.95, a sweep chunk 1.01, a passive quarter car 0.94
        and a skyhook ride 0.97.  The mark goes on every inner kernel; the kernels
        Python calls are left as numba compiles them.  With ``fastmath`` off LLVM keeps
        IEEE semantics, so the results are the same bits (``ab_results`` compares every
        array).  Where numba's internals differ from these
        (another version), nothing is changed.
        """
        from numba.core import codegen, compiler, compiler_machinery, typed_passes

        lib = getattr(codegen, "CPUCodeLibrary", None)
        full = getattr(lib, "_optimize_final_module", None)
        if full is None or not hasattr(compiler, "DefaultPassBuilder") or not all(
                hasattr(typed_passes, n) for n in ("AnnotateTypes", "NativeParforLowering")):
            return None  # pragma: no cover - another numba
        def is_linked(library):
            return getattr(library, "_inerter_linked", False) or _is_body_library(library)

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
                state.library._inerter_ir = _DEFERRED[0]
                return False

        @compiler_machinery.register_pass(mutates_CFG=True, analysis_only=False)
        class InerterBodyLinked(typed_passes.NativeParforLowering):
            _name = "inerter_native_parfor_lowering"

            def run_pass(self, state):
                _IN_BODY[0] += 1
                try:
                    return super().run_pass(state)
                finally:
                    _IN_BODY[0] -= 1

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

    #: whether a marked library's machine code waits for a call from Python
    #: (:func:`_defer_machine_code`): set once that is installed
    _DEFERRED = [False]
    _Compilers = _optimise_once()

    def _defer_machine_code():
        """A function marked ``linked=True`` is compiled to LLVM IR only: no module
        pipeline and no machine code of its own until Python calls it.

        Such a function runs only inside its callers, and each caller links its IR in
        and optimises and compiles the whole again, so the callee's own module pipeline
        and machine code (its callees' copies included, at every level of a call chain)
        were work that nothing ran: in the exact kernel's chain about two fifths of
        LLVM's time.  Here a marked library's ``finalize`` links its callees' IR in and
        stops.  It is cached as that IR (a kind of entry of its own), which is all a
        later caller needs.  Its entry point is a stand-in that, when Python itself
        calls the function (tests and benchmarks call inner kernels directly), runs the
        cheap pipeline, generates the machine code and hands over to numba's own entry
        point, which then serves every later call.  A caller's own machine code is what
        runs, in the compiling process too (where it used to call its callees' own
        copies).  Where numba's internals differ from these, nothing is changed.

        The loop body of a ``parallel=True`` kernel marked ``linked="body"`` and numba's
        two wrappers around it (the gufunc's and the parallel launcher's, each a library
        that links the one before) are waiting libraries too, from the moment they are
        finalised while the kernel is lowered: each used to be optimised and compiled to
        machine code of its own, the whole chain linked in every time, before the kernel's
        module did it all again.  Only the kernel's own code runs, as in a process that
        loads it from the cache.  The lanes kernel's first compile went from about 51 s
        to 34 s, the same bits (``ab_results``).
        """
        import llvmlite.binding as ll
        from numba.core import codegen, cpu, dispatcher
        from numba.core.compiler_lock import global_compiler_lock

        base, jit = codegen.CPUCodeLibrary, codegen.JITCodeLibrary
        gen = getattr(codegen, "JITCPUCodegen", None)
        parts = [(base, "finalize"), (base, "_unserialize"), (base, "_finalize_dynamic_globals"),
                 (base, "_get_module_for_linking"), (jit, "serialize_using_object_code"),
                 (cpu.CPUContext, "get_executable"), (dispatcher.Dispatcher, "add_overload"),
                 (gen, "set_env")]
        if gen is None or not all(hasattr(c, n) for c, n in parts):
            return  # pragma: no cover - another numba
        if getattr(base, "_inerter_deferred", None) is not None:
            _DEFERRED[0] = True
            return  # (already done: a reload of this module)
        finalize, unserialize = base.finalize, base._unserialize.__func__
        serialize, executable = jit.serialize_using_object_code, cpu.CPUContext.get_executable
        add_overload, set_env = dispatcher.Dispatcher.add_overload, gen.set_env
        lock = getattr(codegen, "require_global_compiler_lock", lambda: None)

        def waiting(library):
            return getattr(library, "_inerter_ir", False) and not getattr(
                library, "_inerter_built", False)

        unresolved = set()  # functions called before their own compile ended (recursion)
        prefix = ".numba.unresolved$"

        def ir_finalize(self):
            if not getattr(self, "_inerter_ir", False) and _is_body_library(self):
                self._inerter_linked = self._inerter_ir = True
            module = self._final_module
            unresolved.update(gv.name[len(prefix):] for gv in module.global_variables
                              if gv.name.startswith(prefix))
            if waiting(self) and unresolved and any(
                    fn.name in unresolved for fn in module.functions if not fn.is_declaration):
                # a recursive call's target: numba's runtime linker finds it among the
                # engine's modules when first called, so it is compiled as numba does
                self._inerter_ir = False
            if not waiting(self):
                return finalize(self)
            lock()
            self._raise_if_finalized()
            seen = set()
            for library in self._linking_libraries:  # (as numba's finalize links them)
                if library not in seen:
                    self._reload_init.update(library._reload_init)
                    seen.add(library)
                    self._final_module.link_in(library._get_module_for_linking(),
                                               preserve=True)
            self._final_module.verify()
            self._finalize_dynamic_globals()
            self._finalized = True

        def build(library):
            """The machine code of a waiting library (Python calls its function)."""
            if not waiting(library):
                return
            library._get_module_for_linking()  # (its callers' copy, before optimising)
            library._optimize_final_module()  # (the cheap pipeline: it is marked)
            library._final_module.verify()
            library._finalize_final_module()
            library._inerter_built = True  # (only now: a build that raised is tried again)

        def ir_serialize(self):
            if not getattr(self, "_inerter_ir", False):
                return serialize(self)
            self._ensure_finalized()
            return (self.name, "inerter-ir", self._final_module.as_bitcode())

        def ir_unserialize(cls, codegen_, state):
            name, kind, data = state
            if kind != "inerter-ir":
                return unserialize(cls, codegen_, state)
            self = codegen_.create_library(name)
            # its IR (callers link in a copy, _get_module_for_linking; a call from
            # Python compiles it: build)
            self._final_module = ll.parse_bitcode(data)
            self._inerter_linked = self._inerter_ir = True
            self._finalize_dynamic_globals()
            self._finalized = True
            return self

        class Waiting:
            """The entry point of a waiting library's function: builds it at the first
            call from Python, then calls numba's entry point (and puts that into the
            dispatcher's table for every later call)."""

            def __init__(self, context, library, fndesc, env):
                self._args = (context, library, fndesc, env)
                self._entry = None
                self._dispatcher = self._sig = None

            def __call__(self, *args, **kwargs):
                if self._entry is None:
                    with global_compiler_lock:  # (LLVM's state: one thread at a time)
                        if self._entry is None:
                            context, library, fndesc, env = self._args
                            build(library)
                            if not library.get_pointer_to_function(
                                    fndesc.llvm_cpython_wrapper_name):  # (never a null call)
                                raise RuntimeError(f"{fndesc.qualname}: no machine code")
                            entry = executable(context, library, fndesc, env)
                            if self._dispatcher is not None:
                                self._dispatcher._insert(self._sig, entry, False)
                            self._entry = entry
                return self._entry(*args, **kwargs)

        def ir_executable(self, library, fndesc, env):
            library._ensure_finalized()  # (may decide it is not waiting: ir_finalize)
            if not waiting(library):
                return executable(self, library, fndesc, env)
            return Waiting(self, library, fndesc, env)

        def ir_add_overload(self, cres):
            entry = cres.entry_point
            if not isinstance(entry, Waiting):
                return add_overload(self, cres)
            # not in the table numba's C dispatcher looks up: a call from Python goes
            # through compile(), which returns this stand-in
            entry._dispatcher, entry._sig = self, [a._code for a in cres.signature.args]
            self.overloads[tuple(cres.signature.args)] = cres

        def ir_set_env(self, env_name, env):
            if not self._engine.is_symbol_defined(env_name):
                return  # a waiting library's environment: set when it is built
            return set_env(self, env_name, env)

        base._inerter_deferred = (finalize, unserialize, serialize, executable,
                                  add_overload, set_env)
        base.finalize = ir_finalize
        base._unserialize = classmethod(ir_unserialize)
        jit.serialize_using_object_code = ir_serialize
        cpu.CPUContext.get_executable = ir_executable
        dispatcher.Dispatcher.add_overload = ir_add_overload
        gen.set_env = ir_set_env
        _DEFERRED[0] = True

    if _Compilers is not None:
        _defer_machine_code()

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

    def _share_inlined_scopes():
        """Copy an inlined function's IR in linear time, not quadratic.

        To inline a function marked ``inline="always"``, numba's ``InlineWorker.inline_ir``
        copies the callee's IR twice, block by block, each block with ``copy.deepcopy``
        and a fresh memo.  Every block refers to the function's one ``Scope``, and the
        scope to every variable of the function, so each block's copy copied all the
        variables again: blocks times variables.  The exact kernel's inlined loop
        (``_run`` twice in ``carry_segment``, that in ``run_exact``, and the law's
        ``sample``) spent about 8.5 s of its first compile in those copies (numba issues
        #8989, #9204).  Here the blocks of one ``inline_ir`` call share one copy of
        their scope: what numba's copies would be if the scope was copied once.  The
        copies are equal and ``inline_ir`` points every inlined block at the caller's
        scope at its end, so nothing changes but the time: ``run_exact``'s LLVM module is
        the same text, byte for byte (``PYTHONHASHSEED`` fixed), with or without this.
        Where numba's internals differ from these (another version), nothing is changed.
        """
        import copy
        import types

        try:
            from numba.core import inline_closurecall as ic
            from numba.core import ir
        except ImportError:  # pragma: no cover - another numba
            return
        worker = getattr(ic, "InlineWorker", None)
        if (getattr(ic, "copy", None) is not copy or worker is None
                or not hasattr(worker, "inline_ir") or not hasattr(ir, "Block")):
            return  # (another numba, or already done: a reload of this module)

        class SharedScopes(types.ModuleType):
            """``copy`` as ``inline_closurecall`` sees it: a block copied while
            ``scopes`` is a dict shares its scope's copy with the blocks copied before."""

            scopes = None

            def __getattr__(self, name):
                return getattr(copy, name)

            def deepcopy(self, x, memo=None):
                scopes = self.scopes
                if memo is not None or scopes is None or not isinstance(x, ir.Block):
                    return copy.deepcopy(x, memo)
                key = id(x.scope)  # (the original scope lives as long as its blocks)
                memo = {key: scopes[key]} if key in scopes else {}
                out = copy.deepcopy(x, memo)
                scopes.setdefault(key, out.scope)
                return out

        shim = SharedScopes("copy")
        inline_ir = worker.inline_ir

        def shared_inline_ir(self, *args, **kwargs):
            outer, shim.scopes = shim.scopes, {}
            try:
                return inline_ir(self, *args, **kwargs)
            finally:
                shim.scopes = outer

        shared_inline_ir._inerter_original = inline_ir
        worker.inline_ir = shared_inline_ir
        ic.copy = shim

    _share_inlined_scopes()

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
#: (both names kept for the callers that name them); an exact batch runs that loop too,
#: a run per thread, so "exact-batch" is the same kernel again
KERNELS = {"exact": ("", "_laws", "run_exact"), "rk": ("", "_laws", "run_rk"),
           "lanes": ("_exact", "lanes", ""), "control": ("", "_laws", "run_rk"),
           "batch": ("", "_laws", "run_rk_batch"),
           "exact-control": ("", "_laws", "run_exact"),
           "exact-batch": ("", "_laws", "run_exact"),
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

