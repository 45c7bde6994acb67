from __future__ import annotations

import pytest

import hri_workbench as hw
from hri_workbench import widgets


def test_headless_calls_once_with_the_defaults(monkeypatch):
    monkeypatch.setenv("HRI_HEADLESS", "1")
    calls = []

    def plot(k, method, mirror, title):
        calls.append((k, method, mirror, title))
        return "drawn"

    out = hw.widgets.interact(
        plot,
        k=widgets.slider(1, 10, 3),
        method=widgets.dropdown(["a", "b"]),
        mirror=widgets.checkbox(True),
        title="fixed text",
    )
    assert calls == [(3, "a", True, "fixed text")]
    assert out is plot and plot.headless_result == "drawn"


def test_decorator_form(monkeypatch):
    monkeypatch.setenv("HRI_HEADLESS", "yes")
    seen = []

    @hw.widgets.interact(x=widgets.slider(0.0, 1.0, 0.25))
    def show(x):
        seen.append(x)

    assert seen == [0.25] and callable(show)


def test_ipywidgets_controls_give_their_value(monkeypatch):
    import ipywidgets as w

    monkeypatch.setenv("HRI_HEADLESS", "1")
    seen = []
    hw.widgets.interact(lambda n, c: seen.append((n, c)), n=w.IntSlider(value=7), c=w.fixed("C"))
    assert seen == [(7, "C")]


def test_outside_a_kernel_there_is_no_frontend(monkeypatch):
    monkeypatch.delenv("HRI_HEADLESS", raising=False)
    assert not widgets.has_frontend()  # pytest runs no IPython kernel


def test_with_a_frontend_real_widgets_are_displayed(monkeypatch):
    import ipywidgets as w

    shown = []
    monkeypatch.setattr(widgets, "has_frontend", lambda: True)
    monkeypatch.setattr(widgets, "display", shown.append)
    hw.widgets.interact(
        lambda k, m: None, k=widgets.slider(1, 10, 3), m=widgets.dropdown(["x", "y"], "y")
    )
    (panel,) = shown
    assert isinstance(panel, w.interactive)
    sliders = [c for c in panel.children if isinstance(c, w.IntSlider)]
    menus = [c for c in panel.children if isinstance(c, w.Dropdown)]
    assert [(s.value, s.min, s.max) for s in sliders] == [(3, 1, 10)]
    assert [m.value for m in menus] == ["y"]


def test_slider_defaults_and_kinds():
    assert widgets.slider(0, 10).value == 5 and widgets.slider(0, 10).kind == "int_slider"
    s = widgets.slider(0.0, 1.0)
    assert s.kind == "float_slider" and s.value == 0.5 and s.options["step"] == pytest.approx(0.01)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: widgets.slider(5, 1), "min < max"),
        (lambda: widgets.slider(0, 1, 2), "outside"),
        (lambda: widgets.slider(0, 1, 0.5, step=0), "step"),
        (lambda: widgets.dropdown([]), "at least one"),
        (lambda: widgets.dropdown(["a"], "b"), "not one of"),
    ],
)
def test_bad_controls_are_refused(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_interact_needs_a_callable(monkeypatch):
    monkeypatch.setenv("HRI_HEADLESS", "1")
    with pytest.raises(TypeError, match="callable"):
        hw.widgets.interact(42)


def test_overlapping_moves_draw_one_at_a_time_and_the_latest_value_wins():
    import threading

    import ipywidgets as w

    slider = w.IntSlider(value=0, min=0, max=10)
    running, seen, overlapped = [0], [], []

    def draw(k):
        running[0] += 1
        overlapped.append(running[0] > 1)
        seen.append(k)
        if k == 1:  # while the first move draws, two more arrive on other threads
            for v in (2, 3):
                t = threading.Thread(target=setattr, args=(slider, "value", v))
                t.start()
                t.join()
        running[0] -= 1

    widgets._SerialInteractive(draw, k=slider)  # draws once with the initial value
    slider.value = 1
    assert seen == [0, 1, 3]  # 2 was superseded before it could be drawn
    assert not any(overlapped)
    slider.value = 4
    assert seen[-1] == 4


class _Events:
    """The part of IPython's EventManager that the guard uses (``==`` lookups, as IPython's)."""

    def __init__(self, *hooks):
        self.callbacks = {"post_execute": list(hooks)}

    def register(self, event, function):
        if function not in self.callbacks[event]:
            self.callbacks[event].append(function)

    def unregister(self, event, function):
        if function not in self.callbacks[event]:
            raise ValueError(f"{function!r} is not registered")
        self.callbacks[event].remove(function)


def test_the_kernels_drawing_hooks_wait_for_a_panels_draw(monkeypatch):
    """The cause of issue 15's half-drawn figure: pyplot's and matplotlib-inline's post_execute
    hooks, run by a comm message on another thread, drew the figure a panel was drawing."""
    import threading
    import types

    calls, reached = [], threading.Event()

    def flush_figures():
        calls.append("flush")

    def _draw_all_if_interactive():
        calls.append("draw_all")

    def other_hook():
        calls.append("other")
        reached.set()

    events = _Events(other_hook, _draw_all_if_interactive, flush_figures)
    monkeypatch.setattr(widgets, "get_ipython", lambda: types.SimpleNamespace(events=events))
    widgets._guard_draw_hooks()
    widgets._guard_draw_hooks()  # idempotent
    hooks = events.callbacks["post_execute"]
    assert hooks[0] is other_hook  # a hook that does not draw is left alone
    assert [type(h) for h in hooks[1:]] == [widgets._Guarded] * 2
    assert hooks[1] == _draw_all_if_interactive and hooks[2] == flush_figures

    with widgets._PYPLOT:  # a panel is drawing: the hooks, on another thread, must wait
        worker = threading.Thread(target=lambda: [h() for h in list(hooks)])
        worker.start()
        assert reached.wait(timeout=60)  # the worker ran the hook before the drawing ones
        assert calls == ["other"] and worker.is_alive()  # and these wait for the lock
    worker.join(timeout=10)
    assert calls == ["other", "draw_all", "flush"]

    # their owners can still unregister them, and cannot register them twice
    events.register("post_execute", flush_figures)
    assert len(hooks) == 3
    events.unregister("post_execute", _draw_all_if_interactive)
    events.unregister("post_execute", flush_figures)
    assert hooks == [other_hook]
