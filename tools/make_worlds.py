#!/usr/bin/python3
"""Generates murk's environment MJCF files and their heightfields.

    /usr/bin/python3 tools/make_worlds.py

Writes, with fixed seeds (the output is committed):
  models/worlds/machine_shop.xml   an industrial hall, 25 x 15 x 6 m: machines,
                                   workbenches, shelves, pipes, radiators; a lit
                                   half (x < 12.5 m) and a dark half
  models/worlds/mine_drift.xml     an 80 m drift, about 4 x 4 m, rough rock,
                                   rails, timber sets, pole markers every 10 m
  models/worlds/assets/mine_*.png  the drift's rock heightfields and albedo
  models/worlds/assets/shop_*.png  the hall's concrete albedo
  models/worlds/calib_room.xml     a lit 10 x 8 x 4 m room with a heated AprilGrid
                                   (models/targets/aprilgrid_6x6.yaml) on an easel
Material names are the keys of models/materials/thermal.yaml.
"""
from pathlib import Path

import numpy as np
import matplotlib.image as mpimg

ROOT = Path(__file__).resolve().parent.parent
WORLDS = ROOT / "models" / "worlds"


def fbm(rng, rows, cols, octaves=5, base=4):
    """Fractal value noise in [0, 1] on a rows x cols grid."""
    out = np.zeros((rows, cols))
    amp, total = 1.0, 0.0
    for o in range(octaves):
        n = base * 2 ** o
        coarse = rng.random((max(2, n * rows // cols + 1), n + 1))
        ys = np.linspace(0, coarse.shape[0] - 1, rows)
        xs = np.linspace(0, coarse.shape[1] - 1, cols)
        y0 = np.floor(ys).astype(int).clip(0, coarse.shape[0] - 2)
        x0 = np.floor(xs).astype(int).clip(0, coarse.shape[1] - 2)
        ty = (ys - y0)[:, None]
        tx = (xs - x0)[None, :]
        ty, tx = ty * ty * (3 - 2 * ty), tx * tx * (3 - 2 * tx)
        c = coarse
        top = c[y0][:, x0] * (1 - tx) + c[y0][:, x0 + 1] * tx
        bot = c[y0 + 1][:, x0] * (1 - tx) + c[y0 + 1][:, x0 + 1] * tx
        out += amp * (top * (1 - ty) + bot * ty)
        total += amp
        amp *= 0.5
    out /= total
    return (out - out.min()) / (out.max() - out.min())


def tileable_rock(rng, size, light, dark, finest=2.0, coarsest=64.0, slope=1.6):
    """An RGB albedo tile (uint8) of fractal noise that wraps at its edges:
    white noise shaped in the Fourier domain to a 1/f^slope amplitude
    spectrum between wavelengths of `finest` and `coarsest` texels, mapped
    linearly from `dark` to `light` (RGB in [0, 1])."""
    f = np.hypot(*np.meshgrid(np.fft.fftfreq(size), np.fft.fftfreq(size)))
    band = (f >= 1.0 / coarsest) & (f <= 1.0 / finest)
    spectrum = np.fft.fft2(rng.standard_normal((size, size))) * band / np.maximum(f, 1e-9) ** slope
    h = np.real(np.fft.ifft2(spectrum))
    h = np.clip(0.5 + h / (5.0 * h.std()), 0.0, 1.0)
    rgb = np.array(dark)[None, None, :] + h[:, :, None] * (np.array(light) - np.array(dark))[None, None, :]
    return (255.0 * rgb).round().astype(np.uint8)


def texture_assets(extra=""):
    return f"""
    <texture name="concrete_tex" type="2d" file="assets/shop_concrete_albedo.png"/>
    <texture name="wall_tex" type="2d" builtin="checker" rgb1="0.62 0.6 0.55" rgb2="0.5 0.48 0.44" mark="random" random="0.15" markrgb="0.25 0.25 0.25" width="512" height="512"/>
    <texture name="machine_tex" type="2d" builtin="checker" rgb1="0.2 0.35 0.5" rgb2="0.15 0.25 0.38" mark="edge" markrgb="0.9 0.85 0.2" width="256" height="256"/>
    <texture name="hot_tex" type="2d" builtin="checker" rgb1="0.55 0.25 0.2" rgb2="0.4 0.18 0.15" mark="random" random="0.2" markrgb="0.9 0.9 0.9" width="256" height="256"/>
    <texture name="wood_tex" type="2d" builtin="flat" rgb1="0.55 0.4 0.25" mark="random" random="0.4" markrgb="0.35 0.25 0.15" width="256" height="256"/>
    <texture name="box_tex" type="2d" builtin="checker" rgb1="0.7 0.6 0.4" rgb2="0.6 0.5 0.33" mark="cross" markrgb="0.2 0.2 0.2" width="128" height="128"/>
    <texture name="metal_tex" type="2d" builtin="flat" rgb1="0.6 0.62 0.65" mark="random" random="0.2" markrgb="0.4 0.4 0.4" width="256" height="256"/>
    <material name="concrete" texture="concrete_tex" texrepeat="12 8" specular="0.1"/>
    <material name="wall_paint" texture="wall_tex" texrepeat="8 3" specular="0.1"/>
    <material name="steel_machine" texture="machine_tex" texrepeat="2 2" specular="0.4"/>
    <material name="machine_running" texture="hot_tex" texrepeat="2 2" specular="0.4"/>
    <material name="wood" texture="wood_tex" texrepeat="2 1" specular="0.05"/>
    <material name="cardboard" texture="box_tex" texrepeat="1 1" specular="0.05"/>
    <material name="shelf_metal" texture="metal_tex" texrepeat="1 4" specular="0.5"/>
    <material name="pipe_warm" rgba="0.5 0.52 0.55 1" specular="0.6"/>
    <material name="radiator" texture="metal_tex" texrepeat="4 1" rgba="0.9 0.9 0.9 1" specular="0.4"/>{extra}
"""


def machine_shop():
    rng = np.random.default_rng(20190301)
    L, Wd, H = 25.0, 15.0, 6.0
    # Concrete albedo: a 2 m tile of 4 mm texels with stains and aggregate
    # from 1 cm to 20 cm, visible at the camera's pixel footprint.
    mpimg.imsave(WORLDS / "assets" / "shop_concrete_albedo.png",
                 tileable_rock(np.random.default_rng(20190304), 512, (0.68, 0.67, 0.64), (0.36, 0.36, 0.34),
                               finest=2.5, coarsest=48.0, slope=1.3))
    g = []  # geoms
    add = g.append
    add(f'<geom name="floor" type="plane" size="{L/2} {Wd/2} 0.1" pos="{L/2} 0 0" material="concrete"/>')
    add(f'<geom name="ceiling" type="box" size="{L/2} {Wd/2} 0.1" pos="{L/2} 0 {H+0.1}" material="wall_paint"/>')
    add(f'<geom name="wall_w" type="box" size="0.1 {Wd/2} {H/2}" pos="-0.1 0 {H/2}" material="wall_paint"/>')
    add(f'<geom name="wall_e" type="box" size="0.1 {Wd/2} {H/2}" pos="{L+0.1} 0 {H/2}" material="wall_paint"/>')
    add(f'<geom name="wall_n" type="box" size="{L/2} 0.1 {H/2}" pos="{L/2} {Wd/2+0.1} {H/2}" material="wall_paint"/>')
    add(f'<geom name="wall_s" type="box" size="{L/2} 0.1 {H/2}" pos="{L/2} {-Wd/2-0.1} {H/2}" material="wall_paint"/>')
    # Machines in two rows along the hall, leaving a 4 m aisle around y = 0.
    k = 0
    for row_y in (-4.5, 4.5):
        x = 2.0
        while x < L - 2.5:
            sx, sy, sz = rng.uniform(0.6, 1.3), rng.uniform(0.6, 1.4), rng.uniform(0.6, 1.2)
            running = rng.random() < 0.4
            mat = "machine_running" if running else "steel_machine"
            add(f'<geom name="machine{k}" type="box" size="{sx:.2f} {sy:.2f} {sz:.2f}" pos="{x+sx:.2f} {row_y:.2f} {sz:.2f}" material="{mat}"/>')
            add(f'<geom name="machine{k}_top" type="cylinder" size="{0.3*sx:.2f} {0.25*sz:.2f}" pos="{x+sx:.2f} {row_y:.2f} {2*sz+0.25*sz:.2f}" material="{mat}"/>')
            x += 2 * sx + rng.uniform(1.0, 2.2)
            k += 1
    # Workbenches along the south wall, shelves along the north wall.
    for i, x in enumerate(np.arange(2.0, L - 2, 5.0)):
        add(f'<geom name="bench{i}" type="box" size="0.9 0.4 0.04" pos="{x:.2f} {-Wd/2+0.6:.2f} 0.9" material="wood"/>')
        for dx in (-0.8, 0.8):
            add(f'<geom name="bench{i}_leg{int(dx>0)}" type="box" size="0.04 0.35 0.43" pos="{x+dx:.2f} {-Wd/2+0.6:.2f} 0.43" material="shelf_metal"/>')
        add(f'<geom name="shelf{i}" type="box" size="1.0 0.3 1.3" pos="{x+1.5:.2f} {Wd/2-0.45:.2f} 1.3" material="shelf_metal"/>')
        for j in range(3):
            bx = x + 1.5 + rng.uniform(-0.6, 0.6)
            add(f'<geom name="shelf{i}_box{j}" type="box" size="0.2 0.2 0.15" pos="{bx:.2f} {Wd/2-0.75:.2f} {0.6+0.8*j:.2f}" material="cardboard"/>')
    # Warm pipes along both long walls; radiators on the end walls.
    for i, y in enumerate((-Wd/2 + 0.25, Wd/2 - 0.25)):
        add(f'<geom name="pipe{i}" type="cylinder" size="0.08 {L/2}" pos="{L/2} {y} 4.2" euler="0 90 0" material="pipe_warm"/>')
    for i, (x, y) in enumerate(((0.12, -3.0), (0.12, 3.0), (L - 0.12, -2.0), (L - 0.12, 3.5))):
        add(f'<geom name="radiator{i}" type="box" size="0.06 0.8 0.4" pos="{x} {y} 0.7" material="radiator"/>')
    # Ceiling lamps, four in each half (the "dark_" ones are turned off by
    # events); distance attenuation keeps each half lit by its own lamps.
    lights = []
    lamp = 'dir="0 0 -1" cutoff="55" exponent="1" diffuse="1.2 1.2 1.15" attenuation="0.3 0 0.03" castshadow="false"'
    for i, (x, y) in enumerate(((2.5, -3.0), (2.5, 3.0), (8.5, -3.0), (8.5, 3.0))):
        lights.append(f'<light name="lit_lamp{i}" pos="{x} {y} {H-0.3}" {lamp}/>')
    for i, (x, y) in enumerate(((16.5, -3.0), (16.5, 3.0), (22.5, -3.0), (22.5, 3.0))):
        lights.append(f'<light name="dark_lamp{i}" pos="{x} {y} {H-0.3}" {lamp}/>')
    body = "\n    ".join(g + lights)
    return f"""<!-- Generated by tools/make_worlds.py (seed 20190301): do not edit by hand.
     An industrial hall of {L:.0f} x {Wd:.0f} x {H:.0f} m like the paper's machine shop.
     Lights "lit_*" light the west half (x < 12.5 m), "dark_*" the east half:
     scenarios turn groups off with events. -->
<mujoco>
  <visual>
    <headlight active="0"/>
    <quality shadowsize="1024"/>
  </visual>
  <asset>{texture_assets()}  </asset>
  <worldbody>
    {body}
  </worldbody>
</mujoco>
"""


def mine_drift():
    rng = np.random.default_rng(20190302)
    L, half_w, H = 80.0, 2.0, 4.0
    assets = WORLDS / "assets"
    for name, rows, cols in (("floor", 12, 200), ("wall_n", 12, 200), ("wall_s", 12, 200), ("roof", 12, 200)):
        h = fbm(rng, rows, cols, octaves=6, base=6)
        if name == "floor":
            h = 0.35 * h + 0.65 * fbm(rng, rows, cols, octaves=3, base=2) * 0.3
        mpimg.imsave(assets / f"mine_{name}.png", h, cmap="gray", vmin=0.0, vmax=1.0)
    texture_rng = np.random.default_rng(20190303)  # its own: the geometry stays as it was
    # Rock albedo: a 2 m tile of 4 mm texels with structure from 1 cm to 25 cm
    # (gravel, cracks, stains), so that the LED-lit rock shows texture at the
    # camera's 3-8 mm pixel footprint, as in the paper's Fig. 1b and 5c.
    mpimg.imsave(assets / "mine_rock_albedo.png",
                 tileable_rock(texture_rng, 512, (0.55, 0.5, 0.45), (0.16, 0.14, 0.12), finest=2.5, coarsest=64.0))
    mpimg.imsave(assets / "mine_floor_albedo.png",
                 tileable_rock(texture_rng, 512, (0.6, 0.55, 0.5), (0.14, 0.13, 0.12), finest=2.5, coarsest=48.0))
    g = []
    add = g.append
    cx = L / 2 - 5.0  # the drift runs from x = -5 to 75 m
    add(f'<geom name="floor" type="hfield" hfield="mine_floor" pos="{cx} 0 -0.2" material="rock_floor"/>')
    # The roadway is a plane: MuJoCo lights per vertex, and planes are drawn
    # subdivided, so the LED's cone shows on it (a long box would stay dark).
    add(f'<geom name="roadway" type="plane" size="{L/2} 1.3 0.1" pos="{cx} 0 0" material="rock_floor"/>')
    add(f'<geom name="wall_n" type="hfield" hfield="mine_wall_n" pos="{cx} {half_w+0.45} {H/2}" euler="90 0 0" material="rock"/>')
    add(f'<geom name="wall_s" type="hfield" hfield="mine_wall_s" pos="{cx} {-half_w-0.45} {H/2}" euler="-90 0 0" material="rock"/>')
    add(f'<geom name="roof" type="hfield" hfield="mine_roof" pos="{cx} 0 {H+0.45}" euler="180 0 0" material="rock"/>')
    add(f'<geom name="end_w" type="box" size="0.2 {half_w+0.5} {H/2+0.5}" pos="-5.2 0 {H/2}" material="rock"/>')
    add(f'<geom name="end_e" type="box" size="0.2 {half_w+0.5} {H/2+0.5}" pos="{L-4.8} 0 {H/2}" material="rock"/>')
    for i, y in enumerate((-0.6, 0.6)):
        add(f'<geom name="rail{i}" type="box" size="{L/2} 0.03 0.05" pos="{cx} {y} 0.1" material="rail_steel"/>')
    for i, x in enumerate(np.arange(-3.0, L - 6, 5.0)):
        for side, y in (("n", half_w - 0.3), ("s", -half_w + 0.3)):
            add(f'<geom name="set{i}_post_{side}" type="box" size="0.1 0.1 {H/2-0.2:.2f}" pos="{x:.2f} {y:.2f} {H/2-0.1:.2f}" euler="0 {rng.uniform(-3,3):.1f} 0" material="timber"/>')
        add(f'<geom name="set{i}_cap" type="box" size="0.12 {half_w-0.15:.2f} 0.1" pos="{x:.2f} 0 {H-0.3:.2f}" material="timber"/>')
    # Pole markers every 10 m from 0 to 50 m (the paper's ground truth), left
    # of the centre line, with reflective tape.
    for i, x in enumerate(range(0, 51, 10)):
        add(f'<geom name="marker{x}" type="cylinder" size="0.04 0.9" pos="{x} 1.1 0.9" material="marker_pole"/>')
        for j, z in enumerate((0.6, 1.2)):
            add(f'<geom name="marker{x}_tape{j}" type="cylinder" size="0.045 0.05" pos="{x} 1.1 {z}" material="marker_tape"/>')
    # A warm pipe along the south wall and two wet (evaporating, cooler) patches.
    add(f'<geom name="pipe0" type="cylinder" size="0.1 {L/2}" pos="{cx} {-half_w+0.15} 2.8" euler="0 90 0" material="pipe_warm"/>')
    for i, (x, y) in enumerate(((12.0, 0.9), (33.0, -1.0))):
        add(f'<geom name="wet{i}" type="box" size="1.5 0.5 0.005" pos="{x} {y} 0.25" material="wet_rock"/>')
    body = "\n    ".join(g)
    extra = """
    <texture name="rock_tex" type="2d" file="assets/mine_rock_albedo.png"/>
    <texture name="rock_floor_tex" type="2d" file="assets/mine_floor_albedo.png"/>
    <material name="rock" texture="rock_tex" texrepeat="40 3" specular="0.05"/>
    <material name="rock_floor" texture="rock_floor_tex" texrepeat="40 3" specular="0.05"/>
    <material name="wet_rock" rgba="0.2 0.19 0.18 1" specular="0.6"/>
    <material name="timber" texture="wood_tex" texrepeat="1 4" specular="0.05"/>
    <material name="rail_steel" rgba="0.45 0.42 0.4 1" specular="0.5"/>
    <material name="marker_pole" rgba="0.9 0.6 0.1 1" specular="0.2"/>
    <material name="marker_tape" rgba="1 1 1 1" emission="0.3" specular="0.8"/>
    <hfield name="mine_floor" file="assets/mine_floor.png" size="40 2.6 0.25 0.05"/>
    <hfield name="mine_wall_n" file="assets/mine_wall_n.png" size="40 2.6 0.45 0.05"/>
    <hfield name="mine_wall_s" file="assets/mine_wall_s.png" size="40 2.6 0.45 0.05"/>
    <hfield name="mine_roof" file="assets/mine_roof.png" size="40 2.6 0.45 0.05"/>"""
    return f"""<!-- Generated by tools/make_worlds.py (seed 20190302): do not edit by hand.
     An {L:.0f} m mine drift along +x (x = -5 ... 75 m), about 4 x 4 m, with
     rough rock (heightfields), rails, timber sets every 5 m and pole markers
     every 10 m from x = 0 to 50 m.  No light: the vehicle's LED is the only one. -->
<mujoco>
  <visual>
    <headlight active="0" ambient="0 0 0" diffuse="0 0 0" specular="0 0 0"/>
  </visual>
  <asset>{texture_assets(extra)}  </asset>
  <worldbody>
    {body}
  </worldbody>
</mujoco>
"""


# Libapriltag 3.3's tag36h11 (tag36h11.c): the codes of ids 0-35 and where
# each of the 36 data bits lies, (column, row) on the 8 x 8 grid of a tag
# with a one-bit black border, the most significant bit first; a set bit is
# white (apriltag_to_image).
TAG36H11_CODES = (
    0xd7e00984b, 0xdda664ca7, 0xdc4a1c821, 0xe17b470e9, 0xef91d01b1, 0xf429cdd73, 0x5da29225, 0x1106cba43,
    0x223bed79d, 0x21f51213c, 0x33eb19ca6, 0x3f76eb0f8, 0x469a97414, 0x45dcfe0b0, 0x4a6465f72, 0x51801db96,
    0x5eb946b4e, 0x68a7cc2ec, 0x6f0ba2652, 0x78765559d, 0x87b83d129, 0x86cc4a5c5, 0x8b64df90f, 0x9c577b611,
    0xa3810f2f5, 0xaf4d75b83, 0xb59a03fef, 0xbb1096f85, 0xd1b92fc76, 0xd0dd509d2, 0xe2cfda160, 0x2ff497c63,
    0x47240671b, 0x5047a2e55, 0x635ca87c7, 0x691254166)
TAG36H11_BIT_X = (1, 2, 3, 4, 5, 2, 3, 4, 3, 6, 6, 6, 6, 6, 5, 5, 5, 4, 6, 5, 4, 3, 2, 5, 4, 3, 4, 1, 1, 1, 1, 1, 2, 2, 2, 3)
TAG36H11_BIT_Y = (1, 1, 1, 1, 1, 2, 2, 2, 3, 1, 2, 3, 4, 5, 2, 3, 4, 3, 6, 6, 6, 6, 6, 5, 5, 5, 4, 6, 5, 4, 3, 2, 5, 4, 3, 4)


def kalibr_tag_cells(tag_id):
    """The 10 x 10 cells of a Kalibr AprilGrid tag (tag36h11 with a two-bit
    black border), row 0 at the top: True where black."""
    black = np.ones((10, 10), dtype=bool)
    code = TAG36H11_CODES[tag_id]
    for k in range(36):
        if code >> (35 - k) & 1:
            black[TAG36H11_BIT_Y[k] + 1, TAG36H11_BIT_X[k] + 1] = False
    return black


def aprilgrid_rectangles(cols, rows, tag_size, spacing):
    """The black parts of a Kalibr AprilGrid as rectangles (x0, y0, x1, y1) in
    the target frame T of calibration/target.h (origin at tag 0's bottom
    left corner, x along the columns, y up the rows; tag i at row i // cols,
    column i % cols, pitch d = tag_size (1 + spacing)): each tag's black
    cells merged into horizontal runs, and the squares of side
    spacing * tag_size at every corner of the grid of tags, as
    kalibr_create_target_pdf draws them."""
    d, b, g = tag_size * (1 + spacing), tag_size / 10, tag_size * spacing
    out = []
    for i in range(cols * rows):
        x0, y0 = (i % cols) * d, (i // cols) * d
        cells = kalibr_tag_cells(i)
        for r in range(10):
            c = 0
            while c < 10:
                if not cells[r, c]:
                    c += 1
                    continue
                e = c
                while e < 10 and cells[r, e]:
                    e += 1
                top = y0 + tag_size - r * b
                out.append((x0 + c * b, top - b, x0 + e * b, top))
                c = e
    for r in range(rows + 1):
        for c in range(cols + 1):
            out.append((c * d - g, r * d - g, c * d, r * d))
    return out


def calib_room():
    """A lit room with a heated AprilGrid on an easel.  The board's white
    plate and its black pattern are separate geoms of two materials, since
    the thermal camera's temperature is per material (thermal.yaml:
    target_black 45 C, target_white 25 C, as a heated board with a painted
    pattern); the pattern lies 2 mm proud of the plate, without collisions."""
    Lx, Ly, H = 10.0, 8.0, 4.0
    cols = rows = 6
    tag, spacing = 0.25, 0.3  # must match models/targets/aprilgrid_6x6.yaml
    d, gap = tag * (1 + spacing), tag * spacing
    width = cols * d - gap
    lean = np.radians(25.0)  # the easel leans the board back (its top away from -x)
    # Target frame in W: x to the viewer's right (-y of W) for a viewer
    # looking along +x, y up the board, z = x × y out of its face.
    tx = np.array([0.0, -1.0, 0.0])
    ty = np.array([np.sin(lean), 0.0, np.cos(lean)])
    centre = np.array([3.0, 0.0, 1.5])
    origin = centre - tx * width / 2 - ty * width / 2
    g = []
    add = g.append
    add(f'<geom name="floor" type="plane" size="{Lx/2} {Ly/2} 0.1" pos="{Lx/2 - 3} 0 0" material="concrete"/>')
    add(f'<geom name="ceiling" type="box" size="{Lx/2} {Ly/2} 0.1" pos="{Lx/2 - 3} 0 {H+0.1}" material="wall_paint"/>')
    add(f'<geom name="wall_w" type="box" size="0.1 {Ly/2} {H/2}" pos="-3.1 0 {H/2}" material="wall_paint"/>')
    add(f'<geom name="wall_e" type="box" size="0.1 {Ly/2} {H/2}" pos="{Lx - 3 + 0.1} 0 {H/2}" material="wall_paint"/>')
    add(f'<geom name="wall_n" type="box" size="{Lx/2} 0.1 {H/2}" pos="{Lx/2 - 3} {Ly/2+0.1} {H/2}" material="wall_paint"/>')
    add(f'<geom name="wall_s" type="box" size="{Lx/2} 0.1 {H/2}" pos="{Lx/2 - 3} {-Ly/2-0.1} {H/2}" material="wall_paint"/>')
    # The easel: two legs behind the board.
    foot_x = centre[0] + 0.45
    for i, y in enumerate((-0.6, 0.6)):
        add(f'<geom name="easel_leg{i}" type="box" size="0.03 0.03 0.9" pos="{foot_x:.3f} {y} 0.9" material="shelf_metal"/>')
    board = []
    m = 2 * gap  # white margin beyond the corner squares
    w_plate = width + 2 * m
    board.append(f'<geom name="target_plate" type="box" size="{w_plate/2:.4f} {w_plate/2:.4f} 0.005" '
                 f'pos="{width/2:.4f} {width/2:.4f} -0.005" material="target_white"/>')
    for k, (x0, y0, x1, y1) in enumerate(aprilgrid_rectangles(cols, rows, tag, spacing)):
        board.append(f'<geom name="target_black{k}" type="box" size="{(x1-x0)/2:.5f} {(y1-y0)/2:.5f} 0.001" '
                     f'pos="{(x0+x1)/2:.5f} {(y0+y1)/2:.5f} 0.001" material="target_black" contype="0" conaffinity="0"/>')
    xy = " ".join(f"{v:.6f}" for v in np.concatenate([tx, ty]))
    lights = []
    lamp = 'dir="0 0 -1" cutoff="70" exponent="1" diffuse="0.9 0.9 0.88" attenuation="0.5 0 0.02" castshadow="false"'
    for i, (x, y) in enumerate(((0.0, -2.0), (0.0, 2.0), (2.5, -2.0), (2.5, 2.0))):
        lights.append(f'<light name="lamp{i}" pos="{x} {y} {H-0.3}" {lamp}/>')
    body = "\n    ".join(g + lights)
    board_xml = "\n      ".join(board)
    extra = """
    <material name="target_white" rgba="0.92 0.92 0.92 1" specular="0"/>
    <material name="target_black" rgba="0.03 0.03 0.03 1" specular="0"/>"""
    return f"""<!-- Generated by tools/make_worlds.py: do not edit by hand.
     A lit room of {Lx:.0f} x {Ly:.0f} x {H:.0f} m (x = -3 ... {Lx-3:.0f} m) with a heated calibration
     target: a Kalibr AprilGrid of {cols} x {rows} tag36h11 tags, {tag} m, spacing {spacing}
     (models/targets/aprilgrid_6x6.yaml), centred at {centre.tolist()} facing -x, leaning
     back {np.degrees(lean):.0f} deg on an easel.  Body "target" is the target frame T of
     calibration/target.h.  Black parts: material target_black (45 C), white:
     target_white (25 C) in models/materials/thermal.yaml. -->
<mujoco>
  <visual>
    <headlight ambient="0.15 0.15 0.15" diffuse="0 0 0" specular="0 0 0"/>
  </visual>
  <asset>{texture_assets(extra)}  </asset>
  <worldbody>
    {body}
    <body name="target" pos="{origin[0]:.6f} {origin[1]:.6f} {origin[2]:.6f}" xyaxes="{xy}">
      {board_xml}
    </body>
  </worldbody>
</mujoco>
"""


def main():
    (WORLDS / "assets").mkdir(parents=True, exist_ok=True)
    (WORLDS / "machine_shop.xml").write_text(machine_shop())
    (WORLDS / "mine_drift.xml").write_text(mine_drift())
    (WORLDS / "calib_room.xml").write_text(calib_room())
    print("wrote", WORLDS / "machine_shop.xml", WORLDS / "mine_drift.xml", WORLDS / "calib_room.xml")


if __name__ == "__main__":
    main()
