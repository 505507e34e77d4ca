"""Words and layout: every control reachable at 800x600 and on a phone (390x844, with the
side panel folded away until asked for), tooltips that explain the numbers, a stable limb
order while a mark is dragged, clicks beside the picture ignored, readable toggles."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from conftest import App

# A section shown only while in use (the comparison with a reference) hides its buttons with it.
CONTROLS = "header button:visible, aside button:visible, aside #joints li, aside summary"


def _open(browser: Any, server_url: str, width: int, height: int) -> App:
    context = browser.new_context(viewport={"width": width, "height": height}, accept_downloads=True)
    app = App(context.new_page())
    app.page.goto(server_url)
    app.wait("() => window.__sketchpose && window.__sketchpose.state.session.picture.width === 216")
    app.idle()
    app.page.click("#demo-marks")
    app.wait("() => window.__sketchpose.state.session.marks.length === 14")
    app.idle()
    return app


@pytest.fixture
def small(browser: Any, server_url: str) -> Iterator[App]:
    app = _open(browser, server_url, 800, 600)
    yield app
    app.page.context.close()


@pytest.fixture
def phone(browser: Any, server_url: str) -> Iterator[App]:
    app = _open(browser, server_url, 390, 844)
    yield app
    app.page.context.close()


def _unreachable(app: App, selector: str) -> list[str]:
    """The controls that, scrolled to, still do not lie wholly inside the window."""
    vw, vh = app.page.viewport_size["width"], app.page.viewport_size["height"]
    out = []
    for el in app.page.locator(selector).all():
        el.scroll_into_view_if_needed()
        b = el.bounding_box()
        inside = b is not None and b["x"] >= 0 and b["y"] >= 0
        if not (inside and b["x"] + b["width"] <= vw + 0.5 and b["y"] + b["height"] <= vh + 0.5):
            out.append(el.evaluate("e => e.id || e.dataset.joint || e.textContent.trim()"))
    return out


def test_every_control_is_reachable_at_800x600(small: App, artifacts: Path) -> None:
    small.shot(artifacts / "30-layout-800x600.png")
    assert _unreachable(small, CONTROLS) == []
    assert small.page.locator("#limbs button").count() == 4
    assert _unreachable(small, "#limbs button, #mirror, #bodies tbody tr") == []


def test_a_phone_gets_the_picture_and_a_side_panel_on_demand(phone: App, artifacts: Path) -> None:
    canvas = phone.page.locator("#overlay").bounding_box()
    assert canvas["height"] > 400, "the picture is more than a strip"
    assert phone.page.is_hidden("aside")
    phone.shot(artifacts / "31-layout-390x844.png")
    assert _unreachable(phone, "header button:visible") == []
    phone.page.click("#toggle-panel")
    assert phone.page.is_visible("aside")
    phone.shot(artifacts / "32-layout-390x844-panel.png")
    assert _unreachable(phone, CONTROLS) == []
    assert _unreachable(phone, "#limbs button, #mirror, #bodies tbody tr") == []
    phone.page.click('#joints li[data-joint="LeftHand"]')  # the panel's controls work
    assert phone.state()["selected"] == "LeftHand"
    phone.page.click("#toggle-panel")
    assert phone.page.is_hidden("aside")


def test_words_explain_the_numbers(small: App) -> None:
    assert "root-mean-square" in small.page.get_attribute("#residual", "title")
    work = small.page.locator("#limbs li .work").first
    assert "effort" in work.inner_text() and "work the muscles do" in work.get_attribute("title")
    assert "character\u2019s own right" in small.page.inner_text("#sides-note")
    misses = small.page.locator("#limbs li.misses .miss")
    # The drawing's arms are longer than the actor's: their hands miss, each says by how much.
    assert misses.count() >= 1
    for k in range(misses.count()):
        assert "misses its mark by" in misses.nth(k).inner_text()
        assert "too short" in misses.nth(k).get_attribute("title")


def test_the_limb_order_holds_while_a_mark_is_dragged(small: App) -> None:
    order = small.page.eval_on_selector_all("#limbs li", "els => els.map(e => e.dataset.target)")
    start = next(m["xy"] for m in small.state()["session"]["marks"] if m["joint"] == "RightHand")
    small.page.mouse.move(*small.client_xy(start))
    small.page.mouse.down()
    seen = []
    for k in range(1, 11):
        small.page.mouse.move(*small.client_xy([start[0] + 2 * k, start[1] + k]))
        small.idle()
        seen.append(small.page.eval_on_selector_all("#limbs li", "els => els.map(e => e.dataset.target)"))
    small.page.mouse.up()
    small.idle()
    assert all(s == order for s in seen), seen
    assert small.state()["response"]["limbs"][0]["target"] == "RightHand"


def test_a_click_beside_the_picture_places_no_mark(small: App) -> None:
    marks = small.state()["session"]["marks"]
    joint = small.page.get_attribute("#joints li:not(.marked)", "data-joint")
    small.page.click(f'#joints li[data-joint="{joint}"]')
    small.page.mouse.click(*small.client_xy([-8, 100]))  # in the margin left of the picture
    small.idle()
    assert small.state()["session"]["marks"] == marks
    small.page.mouse.click(*small.client_xy([3, 100]))  # just inside: a mark
    small.idle()
    assert {m["joint"] for m in small.state()["session"]["marks"]} == {m["joint"] for m in marks} | {joint}


def _luminance(css: str) -> float:
    r, g, b = (int(v) / 255 for v in css[css.index("(") + 1 : css.index(")")].split(",")[:3])
    lin = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in (r, g, b)]
    return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]


def test_the_toggled_mirror_button_is_readable_on_hover(small: App) -> None:
    small.page.click("#mirror")
    small.wait("() => document.getElementById('mirror').classList.contains('on')")
    small.page.hover("#mirror")
    style = "e => [getComputedStyle(e).color, getComputedStyle(e).backgroundColor]"
    fg, bg = small.page.eval_on_selector("#mirror", style)
    hi, lo = sorted((_luminance(fg), _luminance(bg)), reverse=True)
    assert (hi + 0.05) / (lo + 0.05) >= 4.5, (fg, bg)  # WCAG AA contrast for text
