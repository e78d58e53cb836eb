// Prints one device's gyro calibration, read from imucald through the client library.
//   g++ -std=c++20 client_calibration.cpp $(pkg-config --cflags --libs imucal-client)
//   ./a.out [SOCKET] [DEVICE]
#include <imucal/client.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  const char* socket_path = argc > 1 ? argv[1] : imucal::client::kDefaultSocketPath;
  const char* device = argc > 2 ? argv[2] : "imu0";
  try {
    imucal::client::Client daemon(socket_path);
    const imucal::filter::Calibration c = daemon.calibration(device);
    for (int axis = 0; axis < 3; ++axis) {
      std::printf("%c: scale %.6f +- %.1e, offset %+.3e +- %.1e rad/s%s\n", "xyz"[axis],
                  c.matrix(axis, axis), c.scale_sigma[axis], c.bias_radps[axis],
                  c.bias_sigma_radps[axis], c.observable[axis] ? "" : " (not observable yet)");
    }
    std::printf("%s after %llu samples\n", c.converged ? "converged" : "not converged",
                static_cast<unsigned long long>(c.samples));
    return 0;
  } catch (const imucal::client::ClientError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
