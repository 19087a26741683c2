"""mcrsim: simulation of magnetic continuum robots, driven from Python.

    sim = mcrsim.Simulation("scenes/aortic_arch_medium.yaml")
    sim.step(field=(0, 0, 0.02), insertion_speed=0.01)
    sim.tip_position, sim.node_positions, sim.contacts

See docs/python.md. Environments for learning are in mcrsim.envs.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from . import _mcrsim
from ._mcrsim import Autopilot, SceneError, SimulationError
from ._version import __version__

__all__ = ["Simulation", "SceneError", "SimulationError", "Autopilot", "scenes_dir", "__version__"]


def scenes_dir() -> Path:
    """The folder of the shipped scenes (copied into the package by the build)."""
    return Path(__file__).resolve().parent / "scenes"


class Simulation(_mcrsim.Simulation):
    """One simulation of a scene (a YAML file, or a dict of the same schema with from_dict).

    Bad input raises SceneError (a ValueError) with the CLI's message; a step the solver cannot take raises
    SimulationError.
    """

    def __init__(self, scene, *, _source=None):
        if _source is None:
            _source = _mcrsim.SceneSource.from_file(os.fspath(scene))
        super().__init__(_source)

    @classmethod
    def from_dict(cls, scene: dict, base_dir=None) -> "Simulation":
        """A scene given as a dict (the YAML schema); relative paths are resolved against base_dir (default:
        the current folder)."""
        if not isinstance(scene, dict):
            raise SceneError(f"scene dict: expected a dict, got {type(scene).__name__}")
        source = _mcrsim.SceneSource.from_dict(scene, None if base_dir is None else os.fspath(base_dir))
        return cls(None, _source=source)

    def step(self, field=None, insertion_speed: float = 0.0, insertion=None, gradient=None, force=None) -> None:
        """Advances one time step under the desired field (T, at the control point) and advancer speed (m/s),
        or an inserted length (m); without arguments, under the scene's inputs schedule. A coil-driven eMNS also
        takes a desired gradient at the control point (T/m: dBx/dx, dBx/dy, dBx/dz, dBy/dy, dBy/dz) or a desired
        force on the distal magnet (N)."""
        if field is not None:
            field = np.asarray(field, dtype=float)
            if field.shape != (3,) or not np.all(np.isfinite(field)):
                raise SceneError(f"field: expected three finite numbers in tesla, got {field.tolist()}")
        if not np.isfinite(insertion_speed):
            raise SceneError(f"insertion_speed: expected a finite speed in m/s, got {insertion_speed}")
        if gradient is not None:
            gradient = np.asarray(gradient, dtype=float)
            if gradient.shape != (5,) or not np.all(np.isfinite(gradient)):
                raise SceneError(f"gradient: expected five finite numbers in T/m, got {gradient.tolist()}")
        if force is not None:
            force = np.asarray(force, dtype=float)
            if force.shape != (3,) or not np.all(np.isfinite(force)):
                raise SceneError(f"force: expected three finite numbers in newtons, got {force.tolist()}")
        super().step(field, float(insertion_speed), None if insertion is None else float(insertion), gradient, force)

    def run(self, inputs=None, duration=None, out=None) -> dict:
        """Runs as `mcrsim run` does: the inputs (a CSV path, or an array with the columns
        t,bx,by,bz,insertion_speed[,insertion]; default: the scene's), for `duration` seconds (default: the
        scene's, else the inputs' last time). Returns the tip at every step ('t', 'tip_position',
        'tip_quaternion' [qx, qy, qz, qw]); with `out`, writes the CLI's files there too."""
        out = None if out is None else os.fspath(out)
        if inputs is None or isinstance(inputs, (str, os.PathLike)):
            return super().run(None if inputs is None else os.fspath(inputs), duration, out)
        table = np.asarray(inputs, dtype=float)
        if table.ndim != 2 or table.shape[1] not in (5, 6) or table.shape[0] == 0:
            raise SceneError("inputs: expected an array of rows t,bx,by,bz,insertion_speed[,insertion], "
                             f"got shape {table.shape}")
        columns = "t,bx,by,bz,insertion_speed" + (",insertion" if table.shape[1] == 6 else "")
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "inputs.csv")
            with open(path, "w") as f:
                f.write(columns + "\n")
                for row in table:
                    f.write(",".join(repr(float(v)) for v in row) + "\n")  # repr: exact round trip
            try:
                return super().run(path, duration, out)
            except SceneError as e:
                raise SceneError(str(e).replace(path, "inputs array")) from None

    def __reduce__(self):
        return (_restore, (self.source, self.save_state()))

    def __repr__(self) -> str:
        return f"<mcrsim.Simulation {self.name!r} t={self.t:.4f} s>"


def _restore(source, state):
    sim = Simulation(None, _source=source)
    sim.load_state(state)
    return sim
