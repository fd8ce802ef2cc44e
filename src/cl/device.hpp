#pragma once
// The OpenCL device layer: listing platforms and devices, choosing one from a
// spec, and owning its context and queue. One Device serves every job of a
// run, so they share the context and the program cache.
#include <CL/opencl.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace strata {

struct DeviceInfo {
  int platform = 0;
  int index = 0;  // within the platform
  std::string name;
  std::string platform_name;
  std::string type;  // "cpu", "gpu", "accelerator", "other"
  std::string version;
  std::string driver;
  std::string platform_version;
  bool fp64 = false;
  std::size_t compute_units = 0;
  std::uint64_t max_constant_bytes = 0;  // of one __constant buffer
  std::uint64_t max_alloc_bytes = 0;     // of one buffer
  std::string id() const { return std::to_string(platform) + ":" + std::to_string(index); }
};

// Every device of every platform; empty when no OpenCL platform is installed.
std::vector<DeviceInfo> list_devices();

class Device {
 public:
  // spec: "" (the first CPU device, else the first device), "P:D", "cpu",
  // "gpu", or a case-insensitive substring of the device name. Throws
  // std::runtime_error naming the devices there are when nothing matches.
  static Device open(const std::string& spec = "");

  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::CommandQueue& queue() { return queue_; }
  const cl::Device& device() const { return device_; }
  // What a compiled binary depends on besides its source and options.
  std::string identity() const;

 private:
  DeviceInfo info_;
  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
};

}  // namespace strata
