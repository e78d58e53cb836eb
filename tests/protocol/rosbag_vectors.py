#!/usr/bin/env python3
"""Test-data generator: writes a ROS 1 bag with ROS's own rosbag package (Debian's
python3-rosbag and python3-sensor-msgs), an implementation independent of imucal's.

  rosbag_vectors.py SAMPLES_CSV OUT.bag [options]

  --compression none|bz2|lz4   chunk compression                                  [bz2]
  --imu-topics A[,B...]        sensor_msgs/Imu topics; each row goes to the first, the others
                               carry the same rows, the gyro 2 % larger          [/imu/data]
  --mag-topic T                sensor_msgs/MagneticField topic ("" for none)      [/imu/mag]
  --chunk-size N               bytes per chunk before compression                 [262144]
  --rows N                     only the first N rows of the CSV

The sample CSV (imucal sim) has time_s, gyro xyz [rad/s], accel xyz [m/s^2], mag xyz [uT]. The
header stamps are 1,700,000,000 s plus the row's time; the bag's message times are 3 ms later,
so that a test can tell which one a reader used. A /chatter topic of std_msgs/String sits
between them. Exit code 77 when the packages are not installed (the calling test then skips).
"""
import argparse
import sys

try:
    import rosbag
    import rospy
    from sensor_msgs.msg import Imu, MagneticField
    from std_msgs.msg import String
except ImportError as e:
    print("ROS's rosbag and sensor_msgs for Python are not installed (python3-rosbag, "
          "python3-sensor-msgs): %s" % e, file=sys.stderr)
    sys.exit(77)

BASE_NS = 1_700_000_000_000_000_000
LOG_DELAY_NS = 3_000_000


def ros_time(ns):
    return rospy.Time(ns // 1_000_000_000, ns % 1_000_000_000)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("csv")
    parser.add_argument("out")
    parser.add_argument("--compression", default="bz2", choices=["none", "bz2", "lz4"])
    parser.add_argument("--imu-topics", default="/imu/data")
    parser.add_argument("--mag-topic", default="/imu/mag")
    parser.add_argument("--chunk-size", type=int, default=262144)
    parser.add_argument("--rows", type=int, default=None)
    args = parser.parse_args()
    with open(args.csv) as f:
        next(f)
        rows = [[float(x) for x in line.split(",")] for line in f]
    if args.rows is not None:
        rows = rows[:args.rows]
    imu_topics = args.imu_topics.split(",")
    bag = rosbag.Bag(args.out, "w", compression=args.compression, chunk_threshold=args.chunk_size)
    try:
        for r, (t, gx, gy, gz, ax, ay, az, mx, my, mz) in enumerate(rows):
            stamp_ns = BASE_NS + round(t * 1e9)
            log_time = ros_time(stamp_ns + LOG_DELAY_NS)
            for k, topic in enumerate(imu_topics):
                gain = 1.0 if k == 0 else 1.02
                m = Imu()
                m.header.stamp = ros_time(stamp_ns)
                m.header.frame_id = "imu_link"
                m.orientation.w = 1.0
                m.orientation_covariance[0] = -1.0
                m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = gx * gain, gy * gain, gz * gain
                m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = ax, ay, az
                bag.write(topic, m, log_time)
            if args.mag_topic:
                m = MagneticField()
                m.header.stamp = ros_time(stamp_ns)
                m.header.frame_id = "imu_link"
                m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z = mx * 1e-6, my * 1e-6, mz * 1e-6
                bag.write(args.mag_topic, m, log_time)
            if r % 100 == 0:
                bag.write("/chatter", String(data="row %d" % r), log_time)
    finally:
        bag.close()


if __name__ == "__main__":
    main()
