#!/usr/bin/env python3
"""Writes the bundled example trajectories (test/data/example/): a 10-minute 1 Hz drive around a block
(truth with velocity and attitude) and an estimate of it with a converging error, a constant offset
and a 30 s outage. Standard library only; deterministic. Used by the README's demo command until the
simulator exists."""
import math
import os
import random
import sys

A = 6378137.0
F = 1.0 / 298.257223563
E2 = F * (2.0 - F)
WEEK, TOW0 = 2111, 345600.0
LAT0, LON0, H0 = math.radians(55.4853), math.radians(8.4577), 60.0


def ecef(lat, lon, h):
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
            (n * (1.0 - E2) + h) * math.sin(lat))


def geodetic(x, y, z):
    rho = math.hypot(x, y)
    lat = math.atan2(z, rho * (1.0 - E2))
    for _ in range(10):
        n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
        lat = math.atan2(z + n * E2 * math.sin(lat), rho)
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    h = rho * math.cos(lat) + z * math.sin(lat) - A * math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return lat, math.atan2(y, x), h


def enu_to_ecef_vec(e, n, u, lat=LAT0, lon=LON0):
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return (-so * e - sl * co * n + cl * co * u, co * e - sl * so * n + cl * so * u, cl * n + sl * u)


def drive(t):
    """Rounded-rectangle loop, 8 m/s; returns ENU position, ENU velocity, heading (rad)."""
    speed, side = 8.0, 400.0
    perimeter = 4 * side
    s = (speed * t) % perimeter
    k, r = int(s // side), s % side
    pos = [(r, 0.0), (side, r), (side - r, side), (0.0, side - r)][k]
    vel = [(speed, 0.0), (0.0, speed), (-speed, 0.0), (0.0, -speed)][k]
    heading = math.atan2(vel[0], vel[1]) % (2 * math.pi)
    return pos, vel, heading


def main(out_dir):
    rng = random.Random(20200625)
    os.makedirs(out_dir, exist_ok=True)
    head = "week,tow,x_ecef,y_ecef,z_ecef,lat_deg,lon_deg,h_m,vx_ecef,vy_ecef,vz_ecef,roll_deg,pitch_deg,heading_deg,status,num_sats\n"
    with open(os.path.join(out_dir, "truth.csv"), "w") as ft, open(os.path.join(out_dir, "estimate.csv"), "w") as fe:
        ft.write(head)
        fe.write(head)
        o = ecef(LAT0, LON0, H0)
        for i in range(600):
            t = float(i)
            (e, n), (ve, vn), hdg = drive(t)
            u = 0.5 * math.sin(t / 60.0)
            p = [a + b for a, b in zip(o, enu_to_ecef_vec(e, n, u))]
            v = enu_to_ecef_vec(ve, vn, 0.5 / 60.0 * math.cos(t / 60.0))
            def row(pp, vv, att, st, ns):
                lat, lon, h = geodetic(*pp)
                return "%d,%.6f,%.4f,%.4f,%.4f,%.9f,%.9f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%d,%d\n" % (
                    WEEK, TOW0 + t, pp[0], pp[1], pp[2], math.degrees(lat), math.degrees(lon), h, vv[0], vv[1], vv[2],
                    att[0], att[1], att[2], st, ns)
            ft.write(row(p, v, (0.0, 0.0, math.degrees(hdg)), 1, 0))
            if 300 <= i < 330:  # outage: no estimate
                continue
            decay = math.exp(-t / 90.0)
            de = 0.03 + 1.5 * decay + rng.gauss(0.0, 0.02)
            dn = -0.02 - 1.0 * decay + rng.gauss(0.0, 0.02)
            du = 0.05 + 2.0 * decay + rng.gauss(0.0, 0.04)
            pe = [a + b for a, b in zip(p, enu_to_ecef_vec(de, dn, du))]
            dv = enu_to_ecef_vec(rng.gauss(0, 0.05), rng.gauss(0, 0.05), rng.gauss(0, 0.08))
            ve_ = [a + b for a, b in zip(v, dv)]
            att = (rng.gauss(0, 0.1), rng.gauss(0, 0.1), (math.degrees(hdg) + 0.3 + rng.gauss(0, 0.2)) % 360.0)
            fe.write(row(pe, ve_, att, 6, 14))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "test", "data", "example"))
