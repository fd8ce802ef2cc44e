#include "cl/device.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "core/text.hpp"
#include "strata/error.hpp"

namespace strata {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back()))))
    s.pop_back();
  return s;
}

// The longest --device value: longer than any device's name.
constexpr std::size_t kMaxDeviceSpec = 256;

// P:D, two runs of digits: scanned, since std::regex recurses per character.
bool is_device_id(const std::string& s) {
  const std::size_t colon = s.find(':');
  auto digits = [](std::string_view d) {
    return !d.empty() && d.find_first_not_of("0123456789") == std::string_view::npos;
  };
  return colon != std::string::npos && digits(std::string_view(s).substr(0, colon)) &&
         digits(std::string_view(s).substr(colon + 1));
}

struct Found {
  DeviceInfo info;
  cl::Device device;
};

std::vector<Found> enumerate() {
  std::vector<Found> out;
  std::vector<cl::Platform> platforms;
  cl_uint n = 0;
  // clGetPlatformIDs reports CL_PLATFORM_NOT_FOUND_KHR when the ICD loader
  // finds no driver: that is "no devices", not an error.
  if (clGetPlatformIDs(0, nullptr, &n) != CL_SUCCESS || n == 0) return out;
  cl::Platform::get(&platforms);
  for (std::size_t p = 0; p < platforms.size(); ++p) {
    std::vector<cl::Device> devices;
    try {
      platforms[p].getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      continue;
    }
    for (std::size_t d = 0; d < devices.size(); ++d) {
      DeviceInfo i;
      i.platform = static_cast<int>(p);
      i.index = static_cast<int>(d);
      i.name = trim(devices[d].getInfo<CL_DEVICE_NAME>());
      i.platform_name = trim(platforms[p].getInfo<CL_PLATFORM_NAME>());
      i.platform_version = trim(platforms[p].getInfo<CL_PLATFORM_VERSION>());
      i.version = trim(devices[d].getInfo<CL_DEVICE_VERSION>());
      i.driver = trim(devices[d].getInfo<CL_DRIVER_VERSION>());
      const cl_device_type t = devices[d].getInfo<CL_DEVICE_TYPE>();
      i.type = (t & CL_DEVICE_TYPE_CPU)           ? "cpu"
               : (t & CL_DEVICE_TYPE_GPU)         ? "gpu"
               : (t & CL_DEVICE_TYPE_ACCELERATOR) ? "accelerator"
                                                  : "other";
      i.fp64 = devices[d].getInfo<CL_DEVICE_DOUBLE_FP_CONFIG>() != 0;
      i.compute_units = devices[d].getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      i.max_constant_bytes = devices[d].getInfo<CL_DEVICE_MAX_CONSTANT_BUFFER_SIZE>();
      i.max_alloc_bytes = devices[d].getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      out.push_back({i, devices[d]});
    }
  }
  return out;
}

std::string describe(const std::vector<Found>& all) {
  std::string s;
  for (const auto& f : all) s += "\n  " + f.info.id() + "  " + f.info.type + "  " + f.info.name;
  return s;
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> out;
  try {
    for (auto& f : enumerate()) out.push_back(f.info);
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  return out;
}

Device Device::open(const std::string& spec) {
  std::vector<Found> all;
  try {
    all = enumerate();
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  if (all.empty())
    throw std::runtime_error(
        "no OpenCL device found: install an OpenCL driver (on Debian: apt-get install "
        "pocl-opencl-icd, or run scripts/install-deps.sh) and check with `strata devices`");
  if (spec.size() > kMaxDeviceSpec)
    throw std::runtime_error("--device '" + printable(spec) + "' is " +
                             std::to_string(spec.size()) + " characters long; the limit is " +
                             std::to_string(kMaxDeviceSpec) +
                             "; give an id P:D, cpu, gpu or part of a name");
  const Found* pick = nullptr;
  const std::string s = lower(spec);
  if (s.empty()) {
    for (const auto& f : all)
      if (f.info.type == "cpu") {
        pick = &f;
        break;
      }
    if (!pick) pick = &all.front();
  } else if (s == "cpu" || s == "gpu" || s == "accelerator") {
    for (const auto& f : all)
      if (f.info.type == s) {
        pick = &f;
        break;
      }
  } else if (is_device_id(s)) {
    for (const auto& f : all)
      if (f.info.id() == s) pick = &f;
  } else {
    for (const auto& f : all)
      if (lower(f.info.name).find(s) != std::string::npos) {
        pick = &f;
        break;
      }
  }
  if (!pick)
    throw std::runtime_error(
        "no OpenCL device matches --device '" + printable(spec) +
        "'; give an id P:D, cpu, gpu or part of a name. Devices here:" + describe(all));
  Device d;
  d.info_ = pick->info;
  d.device_ = pick->device;
  try {
    d.context_ = cl::Context(d.device_);
    d.queue_ = cl::CommandQueue(d.context_, d.device_);
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  return d;
}

std::string Device::identity() const {
  return info_.platform_name + "|" + info_.platform_version + "|" + info_.name + "|" +
         info_.version + "|" + info_.driver;
}

}  // namespace strata
