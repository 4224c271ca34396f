#!/usr/bin/env python3
"""Writes the plan_and_check seeds (see the layout in
fuzz_targets/plan_and_check.rs): small made-up worlds, no real data."""
import struct


def u16(v):
    return struct.pack('<H', v)


def world(seed, zones, sensors, start):
    b = bytes([seed, len(zones)])
    for (cx, cy, radii) in zones:
        b += u16(cx) + u16(cy) + bytes([len(radii) - 3])
        for r in radii:
            b += bytes([r, 0])
    b += bytes([len(sensors) - 1])
    for (x, y) in sensors:
        b += u16(x) + u16(y)
    return b + u16(start[0]) + u16(start[1])


def s(u, v):  # a sensor: over the area widened by 5 % per side
    return (int((u + 0.05) / 1.1 * 65535), int((v + 0.05) / 1.1 * 65535))


def st(u, v):  # the start: over the area widened by 1 % per side
    return (int((u + 0.01) / 1.02 * 65535), int((v + 0.01) / 1.02 * 65535))


def z(u, v):  # a zone's centre
    return (int(u * 65535), int(v * 65535))


SEEDS = {
    'seed-empty': world(1, [], [s(0.3, 0.3)], st(0.5, 0.5)),
    'seed-one-building': world(2, [(*z(0.5, 0.5), [200] * 6)],
                               [s(0.2, 0.5), s(0.8, 0.5), s(0.5, 0.9)], st(0.35, 0.5)),
    'seed-outside': world(3, [(*z(0.2, 0.2), [255, 40] * 4)],
                          [s(-0.04, 0.5), s(0.2, 0.2), s(1.03, 0.9)], st(0.6, 0.6)),
    'seed-crowded': world(4, [(*z(0.3, 0.4), [120] * 5), (*z(0.6, 0.6), [90, 20, 90, 20, 90]),
                              (*z(0.45, 0.5), [60] * 3)],
                          [s(0.3 + 0.05 * i, 0.45) for i in range(8)], st(0.5, 0.3)),
}

if __name__ == '__main__':
    for name, data in SEEDS.items():
        with open(f'corpus/plan_and_check/{name}', 'wb') as f:
            f.write(data)
