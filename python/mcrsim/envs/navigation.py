"""NavigationEnv: steer a magnetic catheter through a generated anatomy to a target (Gymnasium API)."""
from __future__ import annotations

import os

import numpy as np

from .. import _mcrsim, scenes_dir
from .render import Fluoroscopy
from .spaces import HAVE_GYMNASIUM, Box, Dict, Discrete

if HAVE_GYMNASIUM:  # pragma: no cover - depends on the machine
    import gymnasium

    _Base = gymnasium.Env
else:
    class _Base:
        """The part of gymnasium.Env the environments use."""

        metadata = {}
        render_mode = None
        spec = None
        _np_random = None

        def reset(self, *, seed=None, options=None):
            if seed is not None or self._np_random is None:
                self._np_random = np.random.default_rng(seed)

        @property
        def np_random(self):
            if self._np_random is None:
                self._np_random = np.random.default_rng()
            return self._np_random

        @property
        def unwrapped(self):
            return self

        def close(self):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *args):
            self.close()
            return False

# Discrete actions: steering (none, turn +-about the field frame's first axis, +-about its second) x advancer
# (push, hold, pull).
DISCRETE_ACTIONS = np.array([[t0, t1, v] for (t0, t1) in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))
                             for v in (1, 0, -1)], dtype=np.float64)

_SETTINGS = ("field_magnitude", "max_turn_rate", "max_insertion_speed", "time_limit", "shape_points",
             "shape_spacing", "progress_reward", "force_threshold", "force_penalty", "target_bonus",
             "failure_penalty")
_PARAMETERS = ("stiffness_scale", "remanence_scale", "field_magnitude", "friction", "anatomy_variant")


def default_scene():
    return scenes_dir() / "aortic_arch_medium.yaml"


def scene_source(scene):
    """A scene path (default: the shipped aortic_arch_medium), a dict (the YAML schema) or a SceneSource."""
    if scene is None:
        scene = default_scene()
    if isinstance(scene, _mcrsim.SceneSource):
        return scene
    if isinstance(scene, dict):
        return _mcrsim.SceneSource.from_dict(scene, None)
    return _mcrsim.SceneSource.from_file(os.fspath(scene))


def make_settings(target=None, **options):
    s = _mcrsim.NavigationSettings()
    s.target = target or ""
    for k, v in options.items():
        if k not in _SETTINGS:
            raise TypeError(f"unknown option {k!r}; expected one of {', '.join(_SETTINGS)}")
        if v is not None:
            setattr(s, k, v)
    return s


def make_randomization(spec):
    """{'stiffness': 0.1, 'remanence': 0.05, 'field': 0.1, 'friction': (0.01, 0.05), 'anatomy': 8}: relative
    tolerances (+-10 %), an absolute friction range, and a number of anatomy variants (vessel dimensions drawn
    within the cited adult ranges; each reset picks one)."""
    r = _mcrsim.Randomization()
    for k, v in (spec or {}).items():
        if k == "anatomy":
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v <= 1000:
                raise ValueError(f"randomization anatomy: expected a number of anatomy variants, 0 .. 1000, got {v!r}")
            r.anatomy_variants = int(v)
            continue
        if k == "friction":
            lo, hi = (v, v) if np.isscalar(v) else v
            if not 0.0 <= lo <= hi <= 2.0:
                raise ValueError(f"randomization friction: expected 0 <= min <= max <= 2, got {v}")
            r.friction_min, r.friction_max = float(lo), float(hi)
        elif k in ("stiffness", "remanence", "field"):
            if not 0.0 <= v < 1.0:
                raise ValueError(f"randomization {k}: expected a relative tolerance in [0, 1), got {v}")
            setattr(r, k, float(v))
        else:
            raise ValueError(f"randomization: unknown key {k!r}; expected stiffness, remanence, field, friction, "
                             "anatomy")
    return r


def make_parameters(spec, nominal):
    p = _mcrsim.EpisodeParameters()
    for k in _PARAMETERS:
        setattr(p, k, getattr(nominal, k))
    for k, v in spec.items():
        if k not in _PARAMETERS:
            raise ValueError(f"parameters: unknown key {k!r}; expected one of {', '.join(_PARAMETERS)}")
        if k == "anatomy_variant":
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"parameters anatomy_variant: expected an integer >= 0, got {v!r}")
            setattr(p, k, int(v))
        else:
            setattr(p, k, float(v))
    return p


def parameters_dict(p):
    return {k: getattr(p, k) for k in _PARAMETERS}


class ObservationLayout:
    """Splits the flat observation of the C++ task into the named parts."""

    def __init__(self, shape_points, image_size=None):
        parts = [("tip_position", (3,)), ("tip_direction", (3,)), ("shape", (shape_points, 3)), ("field", (3,)),
                 ("field_frame", (3, 3)), ("target", (3,)), ("inserted_length", (1,))]
        self.parts = []
        at = 0
        for name, shape in parts:
            size = int(np.prod(shape))
            self.parts.append((name, at, at + size, shape))
            at += size
        self.size = at
        self.image_size = image_size

    def space(self, total_length):
        bound = 10.0  # m: the tip and shape stay near the anatomy
        spaces = {}
        for name, _, _, shape in self.parts:
            if name == "inserted_length":
                spaces[name] = Box(0.0, total_length, shape, np.float64)
            elif name in ("tip_direction", "field_frame"):
                spaces[name] = Box(-1.0, 1.0, shape, np.float64)
            elif name == "field":
                spaces[name] = Box(-1.0, 1.0, shape, np.float64)  # T
            else:
                spaces[name] = Box(-bound, bound, shape, np.float64)
        if self.image_size is not None:
            spaces["image"] = Box(0, 255, (*self.image_size, 3), np.uint8)
        return Dict(spaces)

    def split(self, flat):
        """A dict of views of `flat` (shape (size,), or (n, size) for a batch)."""
        if flat.ndim == 1:
            return {name: flat[a:b] if len(shape) == 1 else flat[a:b].reshape(shape) for name, a, b, shape in self.parts}
        n = flat.shape[0]
        return {name: flat[:, a:b] if len(shape) == 1 else flat[:, a:b].reshape(n, *shape)
                for name, a, b, shape in self.parts}


class NavigationEnv(_Base):
    """Steer the instrument of a task scene to a target with the field direction and the advancer.

    Action (continuous, Box(-1, 1, (3,))): turns of the field direction about the field frame's first and second
    axes (each up to max_turn_rate rad/s) and the advancer speed (up to max_insertion_speed m/s); with
    discrete=True, Discrete(15): one of DISCRETE_ACTIONS. Observation (Dict): tip_position, tip_direction (m),
    shape (shape_points points from the tip back, shape_spacing apart), field (T), field_frame (rows: the two
    turn axes and the field direction), target (a point inside the target region), inserted_length (m), and
    with image_observation=True an RGB fluoroscopy-like image. Reward: progress along the centerline to the
    target (progress_reward per m), minus force_penalty per N of total contact force above force_threshold,
    plus target_bonus at the target. terminated: the tip is in the target; truncated: the time limit, or a
    solver failure (info['error'] says why; step never raises for it).

    Domain randomisation: randomization={'stiffness': 0.1, 'remanence': 0.05, 'field': 0.1,
    'friction': (0.01, 0.05), 'anatomy': 8} draws the episode's parameters at every reset ('anatomy': one of 8
    variants of the vessel anatomy, its lumen radii and centerline geometry scaled within the cited adult
    ranges; info['anatomy'] gives the scales); reset(options={'randomization': {...}}) overrides it for one
    episode and reset(options={'parameters': {'stiffness_scale': 1.1, 'anatomy_variant': 3, ...}}) sets them.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, scene=None, target=None, *, discrete=False, image_observation=False, image_size=(96, 96),
                 render_mode=None, randomization=None, **options):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self._task = _mcrsim.NavigationTask(scene_source(scene), make_settings(target, **options),
                                            make_randomization(randomization))
        self._setup(discrete, image_observation, image_size)

    def _setup(self, discrete, image_observation, image_size):
        task = self._task
        self.discrete = discrete
        self.layout = ObservationLayout(_shape_points(task),
                                        tuple(image_size) if image_observation else None)
        self.observation_space = self.layout.space(task.simulation.total_length)
        self.action_space = Discrete(len(DISCRETE_ACTIONS)) if discrete else Box(-1.0, 1.0, (3,), np.float64)
        self._image_size = tuple(image_size)
        self._renderer = None
        self._renderer_variant = None
        self._needs_reset = True

    # ---- Gymnasium API ----

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = dict(options or {})
        randomization = options.pop("randomization", None)
        parameters = options.pop("parameters", None)
        if options:
            raise ValueError(f"reset options: unknown keys {sorted(options)}; expected randomization, parameters")
        self._task.reset(None if seed is None else int(seed) % 2**64,
                         None if parameters is None else make_parameters(parameters, self._task.parameters),
                         None if randomization is None else make_randomization(randomization))
        self._needs_reset = False
        info = self._info()
        self._parameters, self._path_length = info["parameters"], info["path_length"]
        return self._observation(self._task.observe()), info

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("reset() must be called before step() (and after an episode ends)")
        flat, reward, terminated, truncated, error, progress, force, t, s, distance = \
            self._task.step_observe(self._continuous(action))
        self._needs_reset = terminated or truncated
        info = {"t": t, "path_progress": s, "path_length": self._path_length, "distance_to_target": distance,
                "parameters": dict(self._parameters), "error": error, "progress": progress, "contact_force": force}
        return self._observation(flat), reward, terminated, truncated, info

    def render(self):
        return self._render(self._task.simulation)

    # ---- extras ----

    @property
    def simulation(self):
        """The current episode's simulation (read-outs: node_positions, contacts, ...)."""
        return self._task.simulation

    @property
    def task(self):
        return self._task

    @property
    def parameters(self):
        return parameters_dict(self._task.parameters)

    def action_towards(self, direction, speed):
        """The continuous action that turns the field towards `direction` and advances at `speed` (m/s)."""
        return self._task.action_towards(np.asarray(direction, dtype=float), float(speed))

    def _continuous(self, action):
        if self.discrete:
            return DISCRETE_ACTIONS[int(action)]
        return action

    def _info(self):
        t = self._task
        tip = t.simulation.tip_position
        return {"t": t.simulation.t, "path_progress": t.path_progress, "path_length": t.path_length,
                "distance_to_target": float(np.linalg.norm(tip - t.target_point)),
                "parameters": parameters_dict(t.parameters), "anatomy": t.anatomy_dimensions, "error": None}

    def _observation(self, flat, simulation=None):
        obs = self.layout.split(flat)
        if self.layout.image_size is not None:
            obs["image"] = self._render(simulation or self._task.simulation, self.layout.image_size)
        return obs

    def _render(self, simulation, size=None):
        size = tuple(size or self._image_size)
        variant = self._task.parameters.anatomy_variant
        if (self._renderer is None or (self._renderer.height, self._renderer.width) != size
                or self._renderer_variant != variant):
            self._renderer = Fluoroscopy(self._task.centerlines, self._task.target_point, size)
            self._renderer_variant = variant
        inside = simulation.node_arc_lengths >= simulation.total_length - simulation.inserted_length - 1e-12
        return self._renderer.draw(simulation.node_positions[inside])


def _shape_points(task):
    # The layout's point count: the observation size less the fixed parts.
    return (task.observation_size - (3 + 3 + 3 + 9 + 3 + 1)) // 3
