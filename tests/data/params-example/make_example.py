#!/usr/bin/env python3
"""Writes example.params.json: rovio-a with a hand-made ranging section and a
hand-made 3-bit colour table, encoded here from docs/colors.md's description
(each cell XOR the cell one green step, 2^bits cells, before it; (byte, varint
run) pairs; base64; CRC-32 of the cells), independently of core/color_table.cc.
tests/params_examples_test.cc checks that today's code still reads it and what
it decodes to. Run once; the output is committed and must not be regenerated
to make a test pass."""
import base64, json, zlib

BITS = 3
def cell(r, g, b):  # quantised channels 0..7
    return (r << (2 * BITS)) | (g << BITS) | b

labels = [0] * (1 << (3 * BITS))
for r in range(8):
    for g in range(8):
        for b in range(8):
            if r >= 6 and 2 <= g <= 4 and b <= 2:
                labels[cell(r, g, b)] = 1  # cone: strong red, some green, little blue
            elif g >= 5 and r <= 3 and b <= 3:
                labels[cell(r, g, b)] = 2  # tag: green
stride = 1 << BITS
delta = [labels[i] ^ labels[i - stride] if i >= stride else labels[i] for i in range(len(labels))]
runs = bytearray()
i = 0
while i < len(delta):
    n = 1
    while i + n < len(delta) and delta[i + n] == delta[i]:
        n += 1
    runs.append(delta[i])
    v = n
    while v >= 0x80:
        runs.append((v & 0x7F) | 0x80)
        v >>= 7
    runs.append(v)
    i += n

params = {
    "format": "rovio-params", "version": 1, "robot": "rovio-a",
    "image": {"width": 640, "height": 480},
    "camera": {"fx": 706.0, "fy": 704.0, "cx": 322.5, "cy": 237.0, "distortion": [-0.12, 0.06, 0.0008, -0.0005, 0.0]},
    "heads": {"down": {"height_m": 0.0889, "pitch_deg": 9.0, "forward_m": 0.040, "lateral_m": 0.0, "yaw_deg": 0.0, "roll_deg": 0.0},
              "up": {"height_m": 0.1524, "pitch_deg": 5.5, "forward_m": 0.055, "lateral_m": 0.003, "yaw_deg": 0.0, "roll_deg": 0.0}},
    "hfov_deg": 48.8,
    "ranging": {
        "curves": {
            "ground_down": {"model": "exp2c", "params": {"a": 5.0, "b": -0.01, "c": 0.5, "d": -0.002, "e": 0.1},
                            "valid_px": [250, 479]},
            "stereo": {"model": "exp1", "params": {"a": 2.0, "b": -0.05}, "valid_px": [10, 120]},
        },
        "expected_error_m": {"flat_floor_down": [[0.5, 0.01], [1.0, 0.03], [2.0, 0.10]]},
        "row_noise_px": 0.7,
        "bands": [
            {"from_m": 0.0, "to_m": 0.8, "method": "ground_down", "expected_error_m": 0.012},
            {"from_m": 0.8, "to_m": 2.0, "method": "stereo_geometric", "expected_error_m": 0.04},
            {"from_m": 2.0, "to_m": 6.0, "method": "flat_floor_down", "expected_error_m": 0.15},
        ],
    },
    "colors": {
        "format": "rovio-colors", "version": 1, "classes": ["cone", "tag"], "bits_per_channel": BITS,
        "table": {"encoding": "xor-rle-base64", "crc32": "%08x" % zlib.crc32(bytes(labels)),
                  "data": base64.b64encode(bytes(runs)).decode()},
    },
}
with open("example.params.json", "w") as f:
    json.dump(params, f, indent=1)
    f.write("\n")
