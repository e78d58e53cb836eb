#include "io/sample_csv_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>

#include "imucal/core/error.hpp"
#include "io/decimal_seconds.hpp"
#include "io/special_file.hpp"

namespace imucal::io {
namespace {

// Writes all of [data, data + size) to fd; returns 0 or the errno of the failure.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_name_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

SampleCsvWriter::SampleCsvWriter(std::FILE* out, std::string name, bool with_temperature)
    : stream_(out), name_(std::move(name)), buffer_(new char[kBufferBytes]),
      with_temperature_(with_temperature) {
  append(kHeader);
  if (with_temperature_) append(kTemperatureColumn);
  append("\n");
}

SampleCsvWriter::SampleCsvWriter(const std::string& path, bool with_temperature)
    : name_(path), buffer_(new char[kBufferBytes]), with_temperature_(with_temperature) {
  if (is_special_file(path)) {
    // a device or a pipe: written to as it is, never replaced (special_file.hpp)
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
    append(kHeader);
    if (with_temperature_) append(kTemperatureColumn);
    append("\n");
    return;
  }
  // A hidden name next to the target, so that rename() stays within one file system.
  static std::atomic<unsigned> counter{0};
  const std::string dir = directory_of(path);
  const std::string prefix = dir + "/." + base_name_of(path) + ".tmp" + std::to_string(::getpid());
  int error_number = 0;
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    temp_path_ = prefix + "." + std::to_string(counter.fetch_add(1));
    // 0666 lets the umask decide the final permissions, as for any newly created file.
    fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    error_number = errno;
    if (fd_ < 0 && error_number != EEXIST) break;
  }
  if (fd_ < 0) {
    temp_path_.clear();
    throw InputError(path + ": cannot create: " + std::strerror(error_number));
  }
  append(kHeader);
  if (with_temperature_) append(kTemperatureColumn);
  append("\n");
}

SampleCsvWriter::~SampleCsvWriter() {
  if (finished_) return;
  if (stream_ != nullptr) {
    // Best effort: a destructor cannot report, finish() is the way to learn of errors.
    if (used_ > 0) std::fwrite(buffer_.get(), 1, used_, stream_);
    std::fflush(stream_);
  } else if (fd_ >= 0) {
    ::close(fd_);
    if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
  }
}

void SampleCsvWriter::fail(const char* what, int error_number) const {
  throw InputError(name_ + ": " + what + ": " + std::strerror(error_number));
}

void SampleCsvWriter::append(std::string_view text) {
  if (used_ + text.size() > kBufferBytes) drain();
  std::memcpy(buffer_.get() + used_, text.data(), text.size());
  used_ += text.size();
}

void SampleCsvWriter::drain() {
  if (used_ == 0) return;
  if (stream_ != nullptr) {
    if (std::fwrite(buffer_.get(), 1, used_, stream_) != used_) {
      fail("cannot write", errno != 0 ? errno : EIO);
    }
  } else if (const int error_number = write_all(fd_, buffer_.get(), used_); error_number != 0) {
    fail("cannot write", error_number);
  }
  used_ = 0;
}

void SampleCsvWriter::write(const ImuSample& sample) {
  if (used_ + kMaxRowBytes > kBufferBytes) drain();
  char* p = buffer_.get() + used_;
  char* const last = buffer_.get() + kBufferBytes;

  p = seconds_to_chars(p, last, sample.time_ns).ptr;
  const auto put = [&](const Vec3d& v, bool present) {
    for (const double x : v) {
      *p++ = ',';
      if (present) p = std::to_chars(p, last, x).ptr;
    }
  };
  put(sample.gyro_radps, sample.has_gyro());
  put(sample.accel_mps2, sample.has_accel());
  put(sample.mag_uT, sample.has_mag());
  if (with_temperature_) {
    *p++ = ',';
    if (sample.has_temperature()) p = std::to_chars(p, last, sample.temperature_degC).ptr;
  }
  *p++ = '\n';

  used_ = static_cast<std::size_t>(p - buffer_.get());
  ++rows_;
}

void SampleCsvWriter::finish() {
  if (finished_) return;
  drain();
  finished_ = true;
  if (stream_ != nullptr) {
    if (std::fflush(stream_) != 0) fail("cannot write", errno);
    return;
  }
  if (temp_path_.empty()) {  // written directly to a device or a pipe
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0) fail("cannot write", errno);
    return;
  }
  // Data must be on disk before the rename makes it visible under the final name.
  if (::fsync(fd_) != 0) {
    const int error_number = errno;
    ::close(fd_);
    ::unlink(temp_path_.c_str());
    fail("cannot write", error_number);
  }
  const int closed = ::close(fd_);
  const int close_errno = errno;
  fd_ = -1;
  if (closed != 0) {
    ::unlink(temp_path_.c_str());
    fail("cannot write", close_errno);
  }
  if (::rename(temp_path_.c_str(), name_.c_str()) != 0) {
    const int error_number = errno;
    ::unlink(temp_path_.c_str());
    fail("cannot rename temporary file into place", error_number);
  }
  // Persist the directory entry too; failure here leaves a correct file, so it is not reported.
  const int dir_fd = ::open(directory_of(name_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace imucal::io
