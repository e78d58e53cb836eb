#!/usr/bin/env bash
# Converts an imu_tk recording (two text files, each line "time_s c1 c2 c3" in raw 16-bit counts
# about a zero of 32768) into the sample CSV of docs/contracts.md §2, with nominal datasheet
# sensitivities. The calibrator then has to find the real ones.
#   tools/imu_tk_to_csv.sh ACC_FILE GYRO_FILE > out.csv
# Nominal values (override through the environment):
#   IMU_TK_ZERO_COUNTS   32768
#   IMU_TK_GYRO_RADPS    2.1e-4 rad/s per count
#   IMU_TK_ACCEL_MPS2    2.6e-3 m/s² per count
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: tools/imu_tk_to_csv.sh ACC_FILE GYRO_FILE > out.csv" >&2
  exit 2
fi
for f in "$1" "$2"; do
  [ -r "$f" ] || { echo "imu_tk_to_csv: cannot read $f" >&2; exit 1; }
done
exec awk -v zero="${IMU_TK_ZERO_COUNTS:-32768}" -v kg="${IMU_TK_GYRO_RADPS:-2.1e-4}" \
  -v ka="${IMU_TK_ACCEL_MPS2:-2.6e-3}" -v accfile="$1" -v gyrfile="$2" '
BEGIN {
  OFS = ","
  print "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2"
  line = 0
  while ((ra = getline a < accfile) > 0) {
    ++line
    if ((rg = getline g < gyrfile) <= 0) {
      printf "imu_tk_to_csv: %s ends at line %d, before %s\n", gyrfile, line, accfile > "/dev/stderr"
      exit 1
    }
    na = split(a, fa, " "); ng = split(g, fg, " ")
    if (na != 4 || ng != 4) {
      printf "imu_tk_to_csv: line %d: expected 4 numbers in each file, got %d and %d\n", line, na, ng > "/dev/stderr"
      exit 1
    }
    if (fa[1] != fg[1]) {
      printf "imu_tk_to_csv: line %d: times differ (%s in %s, %s in %s)\n", line, fa[1], accfile, fg[1], gyrfile > "/dev/stderr"
      exit 1
    }
    printf "%.6f,%.7e,%.7e,%.7e,%.6f,%.6f,%.6f\n", fa[1] + 0, \
      (fg[2] - zero) * kg, (fg[3] - zero) * kg, (fg[4] - zero) * kg, \
      (fa[2] - zero) * ka, (fa[3] - zero) * ka, (fa[4] - zero) * ka
  }
  if (ra < 0) { printf "imu_tk_to_csv: cannot read %s\n", accfile > "/dev/stderr"; exit 1 }
  if ((getline g < gyrfile) > 0) {
    printf "imu_tk_to_csv: %s has more lines than %s (%d)\n", gyrfile, accfile, line > "/dev/stderr"
    exit 1
  }
}'
