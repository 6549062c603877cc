"""The compiled law is its source: with numba's compiler off (``NUMBA_DISABLE_JIT=1``) the
same functions, run as plain Python, fly the same frames; the frame's arrays follow from one
declaration (:data:`adaptive.kernels.FRAME_ARRAYS`); the compiled code is cached once per
version, and a process with a warm cache compiles nothing."""

from __future__ import annotations

import inspect
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from adaptive import kernels
from adaptive.controller import MODES, Controller, ControllerConfig

HERE = Path(__file__).resolve().parent

#: Flies the conftest plant with the paper's law and prints every frame's outputs as JSON:
#: a Clp error (the network grows), then a roll command beyond the ailerons' rate (the QP).
_FLIGHT = """
import json, sys
sys.path.insert(0, {here!r})
from conftest import F15Plant, make_model, roll_doublets
from adaptive.controller import Controller, ControllerConfig
from adaptive.types import RateCommand

controller = Controller(make_model(), ControllerConfig(onboard_scales={{"Clp": 0.5}}))
plant = F15Plant()
rows = []
for frame in range({frames}):
    cmd = roll_doublets(plant.time_s) if frame < {doublets} else RateCommand(10.0, 0.0, 0.0)
    out = controller.step(plant.measurements(), cmd)
    plant.command(out.surface_cmd_rad)
    plant.advance(0.01)
    rows.append([*out.surface_cmd_rad, *out.ref_radps, *out.error_radps, *out.hedge_radps2,
                 *out.net_out_radps2, *out.node_count, out.saturated, out.alloc_fallback])
print(json.dumps(rows))
"""


def _fly(frames: int, doublets: int, **env: str) -> np.ndarray:
    script = _FLIGHT.format(here=str(HERE), frames=frames, doublets=doublets)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            env={**os.environ, **env}, timeout=600, check=True)
    return np.array(json.loads(result.stdout))


def test_the_pure_python_reading_of_the_kernels_flies_the_same_frames() -> None:
    frames, doublets = 400, 280  # 2.8 s of doublets, the network growing, then saturated
    compiled = _fly(frames, doublets)
    python = _fly(frames, doublets, NUMBA_DISABLE_JIT="1")
    assert compiled[doublets, 18:21].max() > 0  # the network grew
    assert compiled[doublets + 10:, 21].mean() > 0.9  # saturated: the QP ran
    np.testing.assert_allclose(python, compiled, rtol=1e-12, atol=1e-15)


def _read_by_the_frame() -> set[str]:
    """The frame arrays the compiled frame's two halves read (``a.NAME`` in their source)."""
    source = "".join(inspect.getsource(f.py_func)
                     for f in (kernels.paper_frame_begin, kernels.paper_frame_end))
    return set(re.findall(r"\ba\.(\w+)", source))


def test_the_frame_reads_exactly_the_declared_arrays() -> None:
    declared = [array.name for array in kernels.FRAME_ARRAYS]
    assert len(set(declared)) == len(declared)
    assert kernels.FrameArrays._fields == tuple(declared)
    assert _read_by_the_frame() == set(declared)
    # the halves take the frame as one value, no array of it one by one
    for half in (kernels.paper_frame_begin, kernels.paper_frame_end):
        names = list(inspect.signature(half.py_func).parameters)
        assert names[:2] == ["inputs", "a"] and not set(names) & set(declared)


@pytest.mark.parametrize("mode", MODES)
def test_the_controllers_parts_and_the_compiled_frame_share_the_declared_arrays(
        model, mode: str) -> None:
    controller = Controller(model, ControllerConfig(mode=mode))
    frame, end = controller._frame_arguments
    reals, counts, flags, layout = frame[:4]
    assert end[:4] == frame[:4]
    buffers = {np.float64: reals, np.int64: counts, np.bool_: flags}
    views = kernels.unpack_frame(reals, counts, flags, layout)  # compiled, from Python
    for array, view in zip(kernels.FRAME_ARRAYS, views, strict=True):
        assert view.dtype == array.dtype and view.ndim == array.ndim, array.name
        assert view.flags.c_contiguous, array.name  # kernels.c_view: typed as Python's arrays
        assert np.shares_memory(view, buffers[array.dtype]), array.name
        owner, _, attribute = array.owner.rpartition(".")
        part = controller._frame_owner(owner)
        if array.owner.startswith("_networks.") and controller.networks is None:
            continue  # mode di: the networks' stand-in is packed, never replaced
        held = getattr(part, attribute)  # what the parts' Python methods work on
        assert held.shape == view.shape, array.name
        assert held.ctypes.data == view.ctypes.data, array.name  # the same memory
        np.testing.assert_array_equal(held, view)


#: Imports the kernels, calls one of them and prints its result, what caches it and how
#: often it was loaded from the cache.
_CALL = """
import importlib.util, os, sys
checkout = os.environ.get("CHECKOUT")
if checkout:  # the package from that folder, not the installed one
    spec = importlib.util.spec_from_file_location(
        "adaptive", os.path.join(checkout, "adaptive", "__init__.py"),
        submodule_search_locations=[os.path.join(checkout, "adaptive")])
    sys.modules["adaptive"] = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sys.modules["adaptive"])
from adaptive import kernels
print(kernels.first_order_accel(1.0, 0.5, 2.0), type(kernels.first_order_accel._cache).__name__,
      sum(kernels.first_order_accel.stats.cache_hits.values()), kernels.__file__,
      "numba.cpython.unicode" in sys.modules)  # a registry of numba's compiler, loaded?
"""


def _call(cache_dir: Path, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", _CALL], capture_output=True, text=True,
                          timeout=300, env={**os.environ, "NF15B_HARNESS_CACHE_DIR":
                                            str(cache_dir), **env})


def test_a_cache_folder_that_cannot_be_written_compiles_in_memory_after_one_line(
        tmp_path: Path) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    proc = _call(blocker / "cache")  # no folder can be made under a file, even by root
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split()[:3] == ["2.0", "NullCache", "0"]  # (2 - 1) / 0.5, uncached
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "warning" in proc.stderr and "NF15B_HARNESS_CACHE_DIR" in proc.stderr


def test_a_second_checkout_of_the_same_version_loads_what_the_first_compiled(
        tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    first = _call(cache)
    assert first.returncode == 0, first.stderr
    assert first.stdout.split()[1:3] == ["_LoadingCache", "0"]  # compiled, and cached
    (folder,) = cache.iterdir()
    assert folder.name.startswith("kernels-") and list(folder.glob("*first_order_accel*.nbi"))
    # the same source in another folder (another checkout), copied now: a newer file
    checkout = tmp_path / "checkout"
    shutil.copytree(HERE.parents[1] / "adaptive", checkout / "adaptive",
                    ignore=shutil.ignore_patterns("__pycache__"))
    second = _call(cache, CHECKOUT=str(checkout))
    assert second.returncode == 0, second.stderr
    result, kind, hits, source, registries = second.stdout.split()
    assert source.startswith(str(checkout))
    assert (result, kind, hits) == ("2.0", "_LoadingCache", "1")  # loaded, not compiled
    assert registries == "False"  # loaded without setting numba's compiler up


#: Flies 0.2 s of the conftest plant in each mode of the paper's law, with the allocation in
#: Python in the last (another QP solver), listing numba's compilations (each compiled
#: function's name, once per signature); prints them, how often the frame was loaded from the
#: cache, and the commands.
_FRAMES = """
import json, sys
from numba.core import event
sys.path.insert(0, {here!r})
compiled = []


class Count(event.Listener):
    def on_start(self, data):
        function = data.data["dispatcher"].py_func
        compiled.append(function.__module__ + "." + function.__qualname__)

    def on_end(self, data):
        pass


event.register("numba:compile", Count())
from conftest import F15Plant, make_model, roll_doublets
from adaptive import kernels
from adaptive.controller import Controller, ControllerConfig

rows = []
for config in ({configs}):
    controller, plant = Controller(make_model(), ControllerConfig(**config)), F15Plant()
    for _ in range(20):
        out = controller.step(plant.measurements(), roll_doublets(plant.time_s))
        plant.command(out.surface_cmd_rad)
        plant.advance(0.01)
        rows.append(list(out.surface_cmd_rad))
stats = kernels.paper_frame_packed.stats
print(json.dumps({{"compiled": compiled, "hits": sum(stats.cache_hits.values()),
                  "rows": rows}}))
"""
_CONFIGS = [{"mode": mode} for mode in MODES] + [{"qp_solver": "daqp"}]


def _frames(cache_dir: Path, configs: list[dict] = _CONFIGS) -> dict:
    script = _FRAMES.format(here=str(HERE), configs=repr(configs))
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=900, env={**os.environ,
                                            "NF15B_HARNESS_CACHE_DIR": str(cache_dir)})
    assert proc.returncode == 0, proc.stderr
    return {**json.loads(proc.stdout), "stderr": proc.stderr}


def _frames_here(plant_factory, flight, configs: list[dict] = _CONFIGS) -> list[list[float]]:
    """The frames of :data:`_FRAMES`, flown in this process (with its cache)."""
    rows = []
    for config in configs:
        controller = Controller(flight.make_model(), ControllerConfig(**config))
        plant = plant_factory()
        for _ in range(20):
            out = controller.step(plant.measurements(), flight.roll_doublets(plant.time_s))
            plant.command(out.surface_cmd_rad)
            plant.advance(0.01)
            rows.append(list(out.surface_cmd_rad))
    return rows


def test_a_fresh_process_with_a_warm_cache_compiles_nothing(plant_factory, flight) -> None:
    """This process's cache (the per-user one) holds every frame once they were flown here
    (loaded, or compiled into it); a fresh process with that cache compiles nothing. That an
    empty cache folder is compiled into is checked above (a second checkout) and by
    ``tests/harness/test_executors.py``."""
    assert kernels.cache_writable(), f"{kernels.cache_folder()}: this process caches nothing"
    here = _frames_here(plant_factory, flight)
    warm = _frames(kernels.cache_folder().parent)
    assert warm["compiled"] == []  # numba compiled nothing: everything came from the cache
    assert warm["hits"] == 1  # the frame, once: one signature for every mode
    assert warm["rows"] == here


@pytest.mark.slow(reason="compiles every frame of the law in memory in a fresh process, about "
                        "20 s of CPU; -m 'not slow' keeps the one kernel compiled in memory "
                        "above")
def test_a_controller_flies_the_same_frames_with_a_cache_folder_that_cannot_be_written(
        tmp_path: Path, plant_factory, flight) -> None:
    """Compiled in memory (nothing loaded from a cache), every mode flies the frames that
    this process flies with its cache."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    uncached = _frames(blocker / "cache")
    (line,) = uncached["stderr"].strip().splitlines()  # one warning line, nothing else
    assert "warning" in line and "NF15B_HARNESS_CACHE_DIR" in line
    assert uncached["compiled"] and uncached["hits"] == 0  # compiled in memory
    # each of the law's functions for one signature: what the frame passes it from its
    # buffers is typed as what Python passes it (kernels.c_view's C-contiguous views)
    own = [name for name in uncached["compiled"] if name.startswith("adaptive.")]
    assert len(own) == len(set(own)), sorted(name for name in own if own.count(name) > 1)
    assert uncached["rows"] == _frames_here(plant_factory, flight)
