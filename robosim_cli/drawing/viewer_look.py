"""What `robosim view` draws around the robot: a ground grid sized to it, soft
lights that cast a contact shadow on the grid, and a mid-grey background on
which white and black parts both stand out. Imports viser's types only through
the server it is given.
"""

from __future__ import annotations

import math

import numpy as np

# A vertical gradient, lighter at the top: mid-grey, so that a white part and a
# black one both differ clearly from it (and it from the grid's lines).
BACKGROUND_TOP = (176, 182, 192)
BACKGROUND_BOTTOM = (150, 156, 166)
GRID_CELL = (122, 128, 138)  # darker than the background: lines on it
GRID_SECTION = (96, 102, 112)
SHADOW_OPACITY = 0.35  # the grid's share of the shadow the robot casts on it


def grid_layout(lo: np.ndarray, hi: np.ndarray, size: float) -> tuple[float, float, np.ndarray]:
    """(side, section, centre) of a square ground grid below the robot whose
    bounding box is lo..hi: a side of 1, 2 or 5 times a power of ten, at least
    twice the robot's footprint (and its size); a section line every power of ten
    that gives 2 to 10 of them across (every metre on a 2 to 10 m grid); centred
    on a whole section under the robot's middle, at the height of its lowest point."""
    footprint = float(np.max(hi[:2] - lo[:2])) if np.all(np.isfinite(hi - lo)) else 0.0
    wanted = max(2 * footprint, size, 1e-6)
    power = 10.0 ** math.floor(math.log10(wanted))
    side = next(k * power for k in (1, 2, 5, 10) if k * power >= wanted * (1 - 1e-9))
    section = 10.0 ** math.floor(math.log10(side) - 0.2)  # 1 m lines for 2 to 10 m
    middle = (lo[:2] + hi[:2]) / 2
    centre = np.array([*(np.round(middle / section) * section), lo[2]], dtype=float)
    return side, section, centre


def background(height: int = 256) -> np.ndarray:
    """The background picture: a vertical gradient, `height` rows of 4 pixels."""
    t = np.linspace(0.0, 1.0, height)[:, None]
    top, bottom = np.array(BACKGROUND_TOP), np.array(BACKGROUND_BOTTOM)
    rows = np.round(top + (bottom - top) * t).astype(np.uint8)
    return np.repeat(rows[:, None, :], 4, axis=1)


def stage(server, lo: np.ndarray, hi: np.ndarray, size: float):
    """Add the ground grid, the lights and the background; the grid's handle."""
    side, section, centre = grid_layout(lo, hi, size)
    scene = server.scene
    scene.set_background_image(background(), format="png")
    scene.configure_default_lights(enabled=True, cast_shadow=True)
    return scene.add_grid(
        "/ground",
        width=side,
        height=side,
        plane="xy",
        cell_size=section / 10,
        section_size=section,
        cell_color=GRID_CELL,
        section_color=GRID_SECTION,
        cell_thickness=0.8,
        section_thickness=1.4,
        shadow_opacity=SHADOW_OPACITY,
        position=tuple(centre),
    )


# viser's number fields (beside each slider) drop a letter silently and can be left
# empty: this script of the page's own refuses what is not part of a number before
# the field takes it (the value stays) and says so in a message; a field left empty
# or unreadable gets its last value back, with the same message. It is robosim's
# own text (nothing from the user's files), run by the image's error handler in
# viser's HTML element.
_NUMBER_FIELDS_JS = (
    "if(!window.robosimNumbers){window.robosimNumbers=1;"
    "const ok=/^[0-9.eE+-]$/;"
    "const setv=Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set;"
    "const say=t=>{let m=document.getElementById('robosim-refused');if(!m){"
    "m=document.createElement('div');m.id='robosim-refused';m.setAttribute('role','alert');"
    "m.style.cssText='position:fixed;left:50%;bottom:1em;transform:translateX(-50%);"
    "z-index:10000;background:#c92a2a;color:#fff;padding:.4em .8em;border-radius:4px;"
    "font:14px sans-serif';document.body.appendChild(m);}m.textContent=t;};"
    "const clear=()=>{const m=document.getElementById('robosim-refused');if(m)m.remove();};"
    "const isNum=e=>e.target instanceof HTMLInputElement"
    "&&e.target.classList.contains('mantine-NumberInput-input');"
    "document.addEventListener('focusin',e=>{if(isNum(e))e.target.dataset.last=e.target.value;},"
    "true);"
    "document.addEventListener('keydown',e=>{if(!isNum(e)||e.ctrlKey||e.metaKey||e.altKey"
    "||e.key.length!==1)return;if(ok.test(e.key)){clear();return;}"
    "e.preventDefault();e.stopPropagation();"
    "say('\u201c'+e.key+'\u201d is not part of a number: the value stays '+e.target.value);},true);"
    "document.addEventListener('focusout',e=>{if(!isNum(e))return;const v=e.target.value.trim();"
    "if(v!==''&&isFinite(Number(v)))return;const last=e.target.dataset.last||'';"
    "setv.call(e.target,last);e.target.dispatchEvent(new Event('input',{bubbles:true}));"
    "say((v===''?'an empty field':'\u201c'+v+'\u201d')+' is not a number: the value stays '"
    "+last);},true);}"
)
NUMBER_FIELDS = (
    '<img alt="" style="display:none" src="data:image/png;base64,AA==" '
    f'onerror="{_NUMBER_FIELDS_JS}">'
)
