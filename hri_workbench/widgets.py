"""Interactive controls that also run headless (the approach of Neuromatch Academy's notebooks).

:func:`interact` shows real ipywidgets when a person is looking at the notebook, and when the
notebook is executed headlessly it calls the function once with the controls' default values, so
that the figure still appears in the executed notebook and its HTML report.

How it tells the two apart
--------------------------
:func:`has_frontend` is false — headless — when any of these holds:

1. ``HRI_HEADLESS`` is set to ``1`` / ``true`` / ``yes``. The workbench's runner
   (:func:`hri_workbench.notebooks.execute`, hence ``hri-workbench run``, ``make reproduce`` and the
   tests) sets it in the kernel's environment.
2. The code does not run in a Jupyter kernel at all (a plain ``python`` script, pytest): there is
   no IPython kernel to send widget messages to.

Any other value of ``HRI_HEADLESS`` leaves the decision to rules 2 and 3. A notebook executed by
another headless tool (plain ``jupyter nbconvert --execute``) without ``HRI_HEADLESS=1`` gets real
widgets, whose static snapshot shows the controls but not the figure: set ``HRI_HEADLESS=1`` there.

One draw at a time
------------------
ipykernel 7 handles comm messages on subshell threads, and the ``comm`` package triggers the
shell's ``pre_execute`` / ``post_execute`` events around every one of them. Two ``post_execute``
hooks draw figures: matplotlib-inline's ``flush_figures`` and pyplot's own
``_draw_all_if_interactive`` (in interactive mode it redraws every stale figure on its canvas).
When a slider's move ran the function on one thread, a message handled meanwhile on another
thread ran those hooks on the figure the function was drawing, on the same Agg canvas, and the
widget kept a partly drawn PNG (seen in the browser after a mouse drag: the top rows only; the
PNG the kernel sent was complete, its pixels were not). So the panel built by :func:`interact`
runs its function one call at a time, holding a process-wide lock that those two hooks are made
to take too; a move that arrives while a draw runs is folded into a single redraw with the
controls' latest values, once the draw ends.

Controls
--------
``slider(min, max, value=..., step=...)`` (an integer slider when all of its numbers are
integers), ``dropdown(options, value=...)``, ``checkbox(value)``, ``fixed(value)``; an
``ipywidgets`` widget (its ``.value`` is the headless default); or any other value, passed as it is.

This is the only module of the package that imports IPython or ipywidgets (DESIGN §2).
"""

from __future__ import annotations

import functools
import numbers
import os
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import ipywidgets as w
from IPython import get_ipython
from IPython.display import display

__all__ = ["Control", "checkbox", "dropdown", "fixed", "has_frontend", "interact", "slider"]

_TRUE = {"1", "true", "yes", "on"}


@dataclass(frozen=True)
class Control:
    """A control description: its kind, default value and options; built into a widget on demand."""

    kind: str
    value: Any
    options: dict

    def widget(self, description: str):
        """The ipywidgets widget for this control."""
        style = {"description_width": "initial"}
        if self.kind == "int_slider":
            return w.IntSlider(
                value=self.value,
                description=description,
                style=style,
                continuous_update=False,
                **self.options,
            )
        if self.kind == "float_slider":
            return w.FloatSlider(
                value=self.value,
                description=description,
                style=style,
                continuous_update=False,
                **self.options,
            )
        if self.kind == "dropdown":
            return w.Dropdown(
                value=self.value, description=description, style=style, **self.options
            )
        if self.kind == "checkbox":
            return w.Checkbox(value=self.value, description=description, style=style)
        if self.kind == "fixed":
            return w.fixed(self.value)
        raise ValueError(f"unknown control kind {self.kind!r}")


def slider(
    min: float, max: float, value: float | None = None, step: float | None = None
) -> Control:
    """A slider from ``min`` to ``max``; ``value`` defaults to the middle (rounded for integers)."""
    if not (isinstance(min, numbers.Real) and isinstance(max, numbers.Real)) or not min < max:
        raise ValueError(f"slider needs numbers min < max, got min={min!r}, max={max!r}")
    integral = all(
        isinstance(v, numbers.Integral) for v in (min, max, value, step) if v is not None
    )
    if value is None:
        value = (min + max) // 2 if integral else (min + max) / 2
    if not min <= value <= max:
        raise ValueError(f"slider value {value!r} is outside [{min!r}, {max!r}]")
    if step is None:
        step = 1 if integral else (max - min) / 100
    if step <= 0:
        raise ValueError(f"slider step must be positive, got {step!r}")
    kind = "int_slider" if integral else "float_slider"
    return Control(kind, value, {"min": min, "max": max, "step": step})


def dropdown(options: Sequence[Any], value: Any = None) -> Control:
    """A drop-down list; ``value`` defaults to the first option."""
    options = list(options)
    if not options:
        raise ValueError("dropdown needs at least one option")
    if value is None:
        value = options[0]
    if value not in options:
        raise ValueError(f"dropdown value {value!r} is not one of the options {options!r}")
    return Control("dropdown", value, {"options": options})


def checkbox(value: bool = False) -> Control:
    """A check box."""
    return Control("checkbox", bool(value), {})


def fixed(value: Any) -> Control:
    """A value passed to the function as it is, with no control shown."""
    return Control("fixed", value, {})


def has_frontend() -> bool:
    """Whether widgets can be shown: see the module docstring for the rules."""
    flag = os.environ.get("HRI_HEADLESS", "").strip().lower()
    if flag in _TRUE:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def _default(control: Any) -> Any:
    if isinstance(control, Control):
        return control.value
    if isinstance(control, w.fixed):
        return control.value
    if isinstance(control, w.ValueWidget):
        return control.value
    return control


def _as_widget(name: str, control: Any):
    if isinstance(control, Control):
        return control.widget(name)
    if isinstance(control, w.Widget | w.fixed):
        return control
    return w.fixed(control)


# held while a panel's function draws, and by the kernel's drawing hooks (_guard_draw_hooks)
_PYPLOT = threading.RLock()

# post_execute hooks that draw open pyplot figures: matplotlib-inline's flush and pyplot's own
# redraw of stale figures in interactive mode (matplotlib.pyplot.install_repl_displayhook)
_DRAWING_HOOKS = ("flush_figures", "_draw_all_if_interactive")


class _Guarded:
    """A post_execute hook that runs holding :data:`_PYPLOT`.

    It compares equal to the hook it wraps, so that the hook's owner can still unregister it
    (``shell.events.unregister`` looks it up with ``==``) and cannot register it twice.
    """

    def __init__(self, hook: Callable):
        self.hook = hook
        functools.update_wrapper(self, hook)

    def __call__(self, *args, **kwargs):
        with _PYPLOT:
            return self.hook(*args, **kwargs)

    def __eq__(self, other):
        return other is self or other is self.hook

    def __hash__(self):
        return hash(self.hook)


def _guard_draw_hooks() -> None:
    """Make the kernel's post_execute hooks that draw figures take :data:`_PYPLOT`.

    Each hook is replaced in place by a :class:`_Guarded` one. Done on every redraw (a scan of
    a short list), since the hooks are registered only once pyplot is imported, which may come
    after the panel is built.
    """
    shell = get_ipython()
    if shell is None:
        return
    hooks = shell.events.callbacks.get("post_execute", [])
    for i, hook in enumerate(hooks):
        if not isinstance(hook, _Guarded) and getattr(hook, "__name__", "") in _DRAWING_HOOKS:
            hooks[i] = _Guarded(hook)


class _SerialInteractive(w.interactive):
    """``ipywidgets.interactive`` whose updates never overlap; the latest values win."""

    def __init__(self, *args, **kwargs):
        self._guard = threading.Lock()  # protects the two flags below
        self._running = False
        self._again = False
        super().__init__(*args, **kwargs)

    def update(self, *args):
        """Redraw with the controls' current values.

        While a redraw runs, a call only asks for one more redraw after it, with the values of
        that moment.
        """
        with self._guard:
            if self._running:
                self._again = True
                return
            self._running = True
        try:
            while True:
                _guard_draw_hooks()
                with _PYPLOT:
                    super().update(*args)  # reads the controls' values as they are now
                with self._guard:
                    if not self._again:
                        return
                    self._again = False
        finally:
            with self._guard:
                self._running = False


def interact(fn: Callable | None = None, /, **controls: Any):
    """Show ``fn`` with a control per keyword argument, or call it once when headless.

    Usable as a call, ``interact(plot, k=slider(1, 10, 3))``, or as a decorator,
    ``@interact(k=slider(1, 10, 3))``.

    Parameters
    ----------
    fn : callable
        Called with one keyword argument per control.
    **controls
        :class:`Control` objects, ipywidgets widgets, or plain values (passed unchanged).

    Returns
    -------
    callable
        ``fn`` itself (as ``ipywidgets.interact`` does), so the decorator form keeps the function.
        Headless, the result of the single call is kept in ``fn.headless_result``.
    """
    if fn is None:
        return lambda f: interact(f, **controls)
    if not callable(fn):
        raise TypeError(f"interact needs a callable first, got {type(fn).__name__}")
    if not has_frontend():
        result = fn(**{name: _default(c) for name, c in controls.items()})
        try:
            fn.headless_result = result
        except AttributeError:  # builtins and bound methods take no attributes
            pass
        return fn
    panel = _SerialInteractive(fn, **{name: _as_widget(name, c) for name, c in controls.items()})
    display(panel)
    return fn
