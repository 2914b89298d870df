#!/bin/sh
# Runs the host-built vcan_raw_probe (on PATH) against the guest's vcan0.
set -eu
vcan_raw_probe
