// The device's evdev node through libevdev, for machines without spacenavd. 3Dconnexion devices
// announce relative axes (REL_X..REL_RZ) that carry the current deflection, not deltas; some send
// absolute axes (ABS_X..ABS_RZ). The kernel drops zero-valued relative events, so an axis missing
// from a report reads 0, and all axes read 0 after rel_idle_s without a report.
#include <dirent.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <libevdev/libevdev.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

#include "mkp/operator/devices.hpp"

namespace mkp::op {

namespace {
constexpr unsigned kRelCodes[6] = {REL_X, REL_Y, REL_Z, REL_RX, REL_RY, REL_RZ};
constexpr unsigned kAbsCodes[6] = {ABS_X, ABS_Y, ABS_Z, ABS_RX, ABS_RY, ABS_RZ};

double nowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

struct EvdevSource::Impl {
  const OperatorConfig& cfg;
  LogSink log;
  std::string dir;
  int fd = -1;
  libevdev* dev = nullptr;
  std::string path;
  bool abs_axes = false;
  double full_scale[6] = {};
  std::array<double, 6> frame_raw{};  // values seen since the last SYN_REPORT
  bool frame_seen[6] = {};
  std::array<double, 6> abs_raw{};
  Axes last_sent{};
  double last_report_s = 0;
  bool idle_zeroed = true;

  Impl(const OperatorConfig& c, LogSink l, std::string d)
      : cfg(c), log(std::move(l)), dir(std::move(d)) {}

  void closeDev() {
    if (dev) libevdev_free(dev);
    if (fd >= 0) ::close(fd);
    dev = nullptr;
    fd = -1;
    path.clear();
  }

  void emit(const Axes& a, const EventSink& sink) {
    if (a == last_sent) return;
    last_sent = a;
    DeviceEvent e;
    e.type = DeviceEvent::Type::kMotion;
    e.axes = a;
    sink(e);
  }

  void syn(const EventSink& sink) {
    std::array<double, 6> norm{};
    for (int i = 0; i < 6; ++i) {
      const double raw = abs_axes ? abs_raw[static_cast<std::size_t>(i)]
                                  : (frame_seen[i] ? frame_raw[static_cast<std::size_t>(i)] : 0.0);
      norm[static_cast<std::size_t>(i)] = normalizeRaw(raw, full_scale[i]);
      frame_seen[i] = false;
    }
    last_report_s = nowS();
    idle_zeroed = false;
    emit(remapAxes(norm, cfg.evdev_remap), sink);
  }

  void handle(const input_event& ev, const EventSink& sink) {
    if (ev.type == EV_REL) {
      for (int i = 0; i < 6; ++i) {
        if (ev.code == kRelCodes[i]) {
          frame_raw[static_cast<std::size_t>(i)] = ev.value;
          frame_seen[i] = true;
        }
      }
    } else if (ev.type == EV_ABS) {
      for (int i = 0; i < 6; ++i) {
        if (ev.code == kAbsCodes[i]) abs_raw[static_cast<std::size_t>(i)] = ev.value;
      }
    } else if (ev.type == EV_KEY) {
      if (ev.value == 2) return;  // auto-repeat
      if (ev.code >= BTN_0 && ev.code <= BTN_9) {
        DeviceEvent e;
        e.type = DeviceEvent::Type::kButton;
        e.button = ev.code - BTN_0;
        e.pressed = ev.value != 0;
        sink(e);
      }
    } else if (ev.type == EV_SYN && ev.code == SYN_REPORT) {
      syn(sink);
    }
  }
};

EvdevSource::EvdevSource(const OperatorConfig& cfg, LogSink log, std::string dir)
    : impl_(std::make_unique<Impl>(cfg, std::move(log), std::move(dir))) {}

EvdevSource::~EvdevSource() { impl_->closeDev(); }

bool EvdevSource::isSixAxisDevice(unsigned vendor, bool all_rel, bool all_abs) {
  return (vendor == 0x046d || vendor == 0x256f) && (all_rel || all_abs);
}

bool EvdevSource::isOpen() const { return impl_->dev != nullptr; }
std::string EvdevSource::path() const { return impl_->path; }
void EvdevSource::close() { impl_->closeDev(); }

bool EvdevSource::open() {
  auto& m = *impl_;
  if (m.dev) return true;
  DIR* d = opendir(m.dir.c_str());
  if (!d) return false;
  std::vector<std::string> nodes;
  while (dirent* de = readdir(d)) {
    if (std::strncmp(de->d_name, "event", 5) == 0) nodes.push_back(m.dir + "/" + de->d_name);
  }
  closedir(d);
  std::sort(nodes.begin(), nodes.end());
  for (const auto& node : nodes) {
    const int fd = ::open(node.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    libevdev* dev = nullptr;
    if (libevdev_new_from_fd(fd, &dev) < 0) {
      ::close(fd);
      continue;
    }
    bool all_rel = true, all_abs = true;
    for (int i = 0; i < 6; ++i) {
      all_rel = all_rel && libevdev_has_event_code(dev, EV_REL, kRelCodes[i]);
      all_abs = all_abs && libevdev_has_event_code(dev, EV_ABS, kAbsCodes[i]);
    }
    const unsigned vendor = static_cast<unsigned>(libevdev_get_id_vendor(dev));
    const unsigned product = static_cast<unsigned>(libevdev_get_id_product(dev));
    if (!isSixAxisDevice(vendor, all_rel, all_abs)) {
      libevdev_free(dev);
      ::close(fd);
      continue;
    }
    m.fd = fd;
    m.dev = dev;
    m.path = node;
    m.abs_axes = !all_rel;
    const std::string id = fmt::format("{:04x}:{:04x}", vendor, product);
    const bool listed = m.cfg.full_scale_by_device.contains(id);
    for (int i = 0; i < 6; ++i) {
      m.full_scale[i] = m.cfg.fullScaleFor(id);
      if (m.abs_axes && !listed) {
        if (const input_absinfo* ai = libevdev_get_abs_info(dev, kAbsCodes[i])) {
          const double fs = std::max(std::abs(static_cast<double>(ai->minimum)),
                                     std::abs(static_cast<double>(ai->maximum)));
          if (fs > 0) m.full_scale[i] = fs;
        }
      }
    }
    std::fill(std::begin(m.frame_seen), std::end(m.frame_seen), false);
    m.abs_raw = {};
    m.last_sent = {};
    m.idle_zeroed = true;
    m.log(fmt::format("evdev device {} \"{}\" ({}, {} axes, full scale {})", node,
                      libevdev_get_name(dev), id, m.abs_axes ? "absolute" : "relative",
                      m.full_scale[0]));
    return true;
  }
  return false;
}

PollResult EvdevSource::poll(int timeout_ms, const EventSink& sink) {
  auto& m = *impl_;
  if (!m.dev) return PollResult::kLost;
  pollfd p{m.fd, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0 && errno != EINTR) {
    m.closeDev();
    return PollResult::kLost;
  }
  if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLIN)) {
    m.closeDev();
    return PollResult::kLost;
  }
  bool any = false;
  if (r > 0) {
    input_event ev;
    for (;;) {
      int rc = libevdev_next_event(m.dev, LIBEVDEV_READ_FLAG_NORMAL, &ev);
      if (rc == LIBEVDEV_READ_STATUS_SYNC) {
        // Events were dropped: resynchronise, then carry on.
        while (rc == LIBEVDEV_READ_STATUS_SYNC) {
          m.handle(ev, sink);
          rc = libevdev_next_event(m.dev, LIBEVDEV_READ_FLAG_SYNC, &ev);
        }
        continue;
      }
      if (rc == LIBEVDEV_READ_STATUS_SUCCESS) {
        m.handle(ev, sink);
        any = true;
        continue;
      }
      if (rc == -EAGAIN) break;
      m.log(fmt::format("evdev device {}: {}", m.path,
                        rc == -ENODEV ? "unplugged" : std::strerror(-rc)));
      m.closeDev();
      return PollResult::kLost;
    }
  }
  if (!m.abs_axes && !m.idle_zeroed && m.cfg.rel_idle_s > 0 &&
      nowS() - m.last_report_s > m.cfg.rel_idle_s) {
    m.idle_zeroed = true;
    m.emit(Axes{}, sink);
  }
  return any ? PollResult::kEvents : PollResult::kIdle;
}

}  // namespace mkp::op
