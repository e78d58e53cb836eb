#!/usr/bin/python3
"""Follows one device's calibration as imucald refines it, through the Python client.

    python3 client_watch.py [SOCKET] [DEVICE] [COUNT]
"""
import sys

import imucal_client

socket_path = sys.argv[1] if len(sys.argv) > 1 else imucal_client.DEFAULT_SOCKET
device = sys.argv[2] if len(sys.argv) > 2 else "imu0"
count = int(sys.argv[3]) if len(sys.argv) > 3 else 5

with imucal_client.Client(socket_path) as daemon:
    print("now:", daemon.calibration(device).scale)
    for note in daemon.watch(device, rate_hz=2, streams=["calibration"]):
        c = note["params"]
        print("scale %s, converged %s" % (["%.5f" % s for s in c["scale"]], c["converged"]))
        count -= 1
        if count == 0:
            break
