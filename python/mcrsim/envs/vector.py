"""VectorEnv: n navigation environments stepped together in C++ threads (the GIL released), with auto-reset."""
from __future__ import annotations

import os

import numpy as np

from .. import _mcrsim
from .navigation import (DISCRETE_ACTIONS, NavigationEnv, ObservationLayout, _shape_points, make_parameters,
                         make_randomization, make_settings, parameters_dict, scene_source)
from .render import Fluoroscopy
from .spaces import Box, Dict, Discrete


class VectorEnv:
    """n NavigationEnv-like environments of one scene, stepped together by `threads` C++ threads (default: one
    per core, at most n).

    reset(seed=s) seeds environment i with s + i (or takes a list of seeds); step(actions) takes an (n, 3) array
    (or n discrete actions) and returns batches: observations as a dict of (n, ...) arrays, rewards,
    terminated, truncated and infos. An environment whose episode ended is reset at once (auto-reset): its row
    holds the new episode's first observation, infos['final_observation'][i] the last one of the old episode
    (infos['_final_observation'][i] is True), infos['error'][i] why a solver failure truncated it. The results
    are bit-identical to n NavigationEnv stepped one after another with the same seeds and actions.
    With image_observation=True the observations also hold 'image', an (n, height, width, 3) uint8 batch of the
    fluoroscopy-like views (drawn in Python after the C++ step; a final_observation has no image, its state having
    been replaced by the auto-reset).
    """

    metadata = NavigationEnv.metadata

    def __init__(self, n, scene=None, target=None, *, threads=None, discrete=False, randomization=None,
                 image_observation=False, image_size=(96, 96), render_mode=None, **options):
        if int(n) < 1:
            raise ValueError(f"n: expected at least one environment, got {n}")
        self.num_envs = int(n)
        threads = min(self.num_envs, os.cpu_count() or 1) if threads is None else int(threads)
        if threads < 1:
            raise ValueError(f"threads: expected at least 1, got {threads}")
        self.render_mode = render_mode
        self._batch = _mcrsim.NavigationBatch(scene_source(scene), make_settings(target, **options),
                                              make_randomization(randomization), self.num_envs, threads)
        task = self._batch.task(0)
        self.discrete = discrete
        self.layout = ObservationLayout(_shape_points(task), tuple(image_size) if image_observation else None)
        self.single_observation_space = self.layout.space(task.simulation.total_length)
        self.single_action_space = Discrete(len(DISCRETE_ACTIONS)) if discrete else Box(-1.0, 1.0, (3,), np.float64)
        self.observation_space = Dict({k: Box(np.broadcast_to(s.low, (self.num_envs, *s.shape)),
                                              np.broadcast_to(s.high, (self.num_envs, *s.shape)),
                                              (self.num_envs, *s.shape), s.dtype)
                                       for k, s in self.single_observation_space.items()})
        self.action_space = (Box(0, len(DISCRETE_ACTIONS) - 1, (self.num_envs,), np.int64) if discrete
                             else Box(-1.0, 1.0, (self.num_envs, 3), np.float64))
        self._renderer = None
        self._renderer_key = None
        self._image_renderers = {}  # per environment: (anatomy variant, Fluoroscopy)
        self._started = False

    @property
    def threads(self):
        return self._batch.threads

    def task(self, i):
        return self._batch.task(i)

    def reset(self, *, seed=None, options=None):
        """options: {'randomization': {...}} for the episodes this reset starts (the constructor's applies to the
        auto-resets), and/or {'parameters': {...}} (every environment) or [{...} or None, ...] (one per
        environment), as NavigationEnv.reset."""
        options = dict(options or {})
        randomization = options.pop("randomization", None)
        parameters = options.pop("parameters", None)
        if options:
            raise ValueError(f"reset options: unknown keys {sorted(options)}; expected randomization, parameters")
        if parameters is None:
            per_env = []
        elif isinstance(parameters, dict):
            per_env = [make_parameters(parameters, self.task(i).parameters) for i in range(self.num_envs)]
        else:
            if len(parameters) != self.num_envs:
                raise ValueError(f"parameters: expected {self.num_envs} entries, got {len(parameters)}")
            per_env = [None if p is None else make_parameters(p, self.task(i).parameters)
                       for i, p in enumerate(parameters)]
        if seed is None:
            seeds = [None] * self.num_envs
        elif np.isscalar(seed):
            seeds = [(int(seed) + i) % 2**64 for i in range(self.num_envs)]
        else:
            seeds = [None if s is None else int(s) % 2**64 for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
        obs = self._batch.reset(seeds, per_env,
                                None if randomization is None else make_randomization(randomization))
        self._started = True
        return self._observations(obs), {"parameters": [parameters_dict(self.task(i).parameters)
                                                       for i in range(self.num_envs)],
                                        "anatomy": [self.task(i).anatomy_dimensions for i in range(self.num_envs)]}

    def step(self, actions):
        if not self._started:
            raise RuntimeError("reset() must be called before step()")
        if self.discrete:
            actions = DISCRETE_ACTIONS[np.asarray(actions, dtype=np.int64).reshape(self.num_envs)]
        actions = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, 3)
        obs, rewards, terminated, truncated, errors, final, progress, force = self._batch.step(actions)
        ended = terminated | truncated
        final_obs = np.empty(self.num_envs, dtype=object)
        if ended.any():
            for i in np.flatnonzero(ended):
                final_obs[i] = self.layout.split(final[i])
        infos = {"error": np.array([e or None for e in errors], dtype=object), "progress": progress,
                 "contact_force": force, "final_observation": final_obs, "_final_observation": ended}
        return self._observations(obs), rewards, terminated, truncated, infos

    def _observations(self, flat):
        obs = self.layout.split(flat)
        if self.layout.image_size is not None:
            obs["image"] = np.stack([self._image(i) for i in range(self.num_envs)])
        return obs

    def _image(self, i):
        """Environment i's fluoroscopy-like image of its current state (drawn in Python, after the C++ step)."""
        task = self.task(i)
        variant = task.parameters.anatomy_variant
        cached = self._image_renderers.get(i)
        if cached is None or cached[0] != variant:
            cached = (variant, Fluoroscopy(task.centerlines, task.target_point, self.layout.image_size))
            self._image_renderers[i] = cached
        sim = task.simulation
        inside = sim.node_arc_lengths >= sim.total_length - sim.inserted_length - 1e-12
        return cached[1].draw(sim.node_positions[inside])

    def render(self, index=0):
        """The fluoroscopy-like image of environment `index`."""
        task = self.task(index)
        key = (index, task.parameters.anatomy_variant)
        if self._renderer is None or self._renderer_key != key:
            self._renderer = Fluoroscopy(task.centerlines, task.target_point, (128, 128))
            self._renderer_key = key
        sim = task.simulation
        inside = sim.node_arc_lengths >= sim.total_length - sim.inserted_length - 1e-12
        return self._renderer.draw(sim.node_positions[inside])

    def close(self):
        self._batch = None

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False
