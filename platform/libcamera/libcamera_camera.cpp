#include "objslam/platform/libcamera_camera.hpp"

#include <sys/mman.h>
#include <time.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <map>
#include <thread>
#include <vector>

#include <libcamera/libcamera.h>

#include "objslam/hal/drop_detector.hpp"
#include "objslam/hal/frame_queue.hpp"
#include "objslam/hal/pixel_convert.hpp"

namespace objslam::platform {
namespace lc = libcamera;

namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool to_hal_format(const lc::PixelFormat& f, hal::PixelFormat& out) {
  if (f == lc::formats::RGB888) { out = hal::PixelFormat::kRGB888; return true; }
  if (f == lc::formats::BGR888) { out = hal::PixelFormat::kBGR888; return true; }
  if (f == lc::formats::XRGB8888) { out = hal::PixelFormat::kXRGB8888; return true; }
  if (f == lc::formats::XBGR8888) { out = hal::PixelFormat::kXBGR8888; return true; }
  if (f == lc::formats::YUYV) { out = hal::PixelFormat::kYUYV; return true; }
  if (f == lc::formats::NV12) { out = hal::PixelFormat::kNV12; return true; }
  return false;
}

struct Completed {
  lc::Request* request = nullptr;
  std::int64_t sensor_ns = 0;
  std::uint64_t sequence = 0;
  bool ok = false;
};

struct MappedBuffer {
  const lc::FrameBuffer* buffer = nullptr;
  hal::ImagePlane planes[2];
  std::vector<std::pair<void*, std::size_t>> maps;  // munmap on teardown
};

}  // namespace

struct LibcameraCamera::Impl {
  LibcameraOptions opt;
  std::string error;
  std::unique_ptr<lc::CameraManager> manager;
  std::shared_ptr<lc::Camera> camera;
  bool acquired = false;
  bool running = false;
  std::unique_ptr<lc::CameraConfiguration> config;
  lc::Stream* stream = nullptr;
  std::unique_ptr<lc::FrameBufferAllocator> allocator;
  std::vector<std::unique_ptr<lc::Request>> requests;
  std::vector<MappedBuffer> mapped;  // index = request cookie
  hal::PixelFormat format = hal::PixelFormat::kRGB888;
  int width = 0, height = 0;
  std::size_t stride0 = 0;
  std::vector<std::uint8_t> rgb;  // allocated once in start()
  std::string label = "libcamera";

  hal::FrameQueue<Completed, 8> queue;
  std::atomic<std::int64_t> last_completion_ns{0};
  hal::DropDetector drops;
  std::uint64_t restarts = 0;
  bool have_offset = false;
  std::int64_t clock_offset_ns = 0;
  lc::Request* held = nullptr;  // request whose buffer backs the last frame

  // libcamera's thread: no allocation, no lock.
  void on_complete(lc::Request* r) {
    if (r->status() == lc::Request::RequestCancelled) return;
    Completed c;
    c.request = r;
    c.ok = r->status() == lc::Request::RequestComplete;
    const lc::FrameBuffer* b = r->findBuffer(stream);
    if (b) {
      c.sequence = b->metadata().sequence;
      c.sensor_ns = static_cast<std::int64_t>(b->metadata().timestamp);
    }
    const auto ts = r->metadata().get(lc::controls::SensorTimestamp);
    if (ts) c.sensor_ns = *ts;
    last_completion_ns.store(monotonic_ns(), std::memory_order_relaxed);
    if (!queue.try_push(c)) requeue(r);  // full: drop now, keep the camera fed
  }

  void requeue(lc::Request* r) {
    r->reuse(lc::Request::ReuseBuffers);
    camera->queueRequest(r);
  }

  int fail(int code, const std::string& msg) {
    error = msg;
    teardown();
    return code;
  }

  int map_buffers() {
    const auto& bufs = allocator->buffers(stream);
    mapped.clear();
    mapped.resize(bufs.size());
    for (std::size_t i = 0; i < bufs.size(); ++i) {
      const lc::FrameBuffer* b = bufs[i].get();
      MappedBuffer& m = mapped[i];
      m.buffer = b;
      // Planes may share one dmabuf: map each fd once, covering all its planes.
      std::map<int, std::size_t> extent;
      for (const auto& p : b->planes()) {
        const std::size_t end = static_cast<std::size_t>(p.offset) + p.length;
        auto& e = extent[p.fd.get()];
        if (end > e) e = end;
      }
      std::map<int, std::uint8_t*> base;
      for (const auto& [fd, len] : extent) {
        void* a = ::mmap(nullptr, len, PROT_READ, MAP_SHARED, fd, 0);
        if (a == MAP_FAILED) return -errno;
        m.maps.emplace_back(a, len);
        base[fd] = static_cast<std::uint8_t*>(a);
      }
      const auto& planes = b->planes();
      const std::size_t n = planes.size() < 2 ? planes.size() : 2;
      for (std::size_t k = 0; k < n; ++k) {
        m.planes[k].data = base[planes[k].fd.get()] + planes[k].offset;
        m.planes[k].length = planes[k].length;
        m.planes[k].stride = stride0;  // NV12's UV plane has the Y stride
      }
      // A single-plane NV12 buffer: the UV plane follows Y.
      if (format == hal::PixelFormat::kNV12 && n == 1) {
        const std::size_t ybytes = stride0 * static_cast<std::size_t>(height);
        if (m.planes[0].length < ybytes) return -EINVAL;
        m.planes[1].data = m.planes[0].data + ybytes;
        m.planes[1].length = m.planes[0].length - ybytes;
        m.planes[1].stride = stride0;
        m.planes[0].length = ybytes;
      }
    }
    return 0;
  }

  int queue_all() {
    for (auto& r : requests) {
      r->reuse(lc::Request::ReuseBuffers);
      const int ret = camera->queueRequest(r.get());
      if (ret < 0) return ret;
    }
    return 0;
  }

  void drain_queue() {
    Completed c;
    while (queue.try_pop(c)) {
    }
  }

  void teardown() {
    if (camera) {
      if (running) camera->stop();
      running = false;
      camera->requestCompleted.disconnect(this);
    }
    drain_queue();
    held = nullptr;
    for (auto& m : mapped)
      for (auto& [a, len] : m.maps) ::munmap(a, len);
    mapped.clear();
    requests.clear();
    if (allocator && stream) allocator->free(stream);
    allocator.reset();
    config.reset();
    stream = nullptr;
    if (camera && acquired) camera->release();
    acquired = false;
    camera.reset();
    if (manager) manager->stop();
    manager.reset();
  }

  int start() {
    if (running) return 0;
    error.clear();
    manager = std::make_unique<lc::CameraManager>();
    int ret = manager->start();
    if (ret < 0) return fail(-ENODEV, "no camera found (camera manager failed to start: " + std::to_string(ret) + ")");
    const auto cams = manager->cameras();
    if (cams.empty()) return fail(-ENODEV, "no camera found");
    camera = opt.camera_id.empty() ? cams.front() : manager->get(opt.camera_id);
    if (!camera) return fail(-ENODEV, "no camera found with id '" + opt.camera_id + "'");
    label = "libcamera:" + camera->id();
    if (camera->acquire() < 0) return fail(-EBUSY, "camera " + camera->id() + " is in use");
    acquired = true;

    config = camera->generateConfiguration({lc::StreamRole::Viewfinder});
    if (!config || config->size() != 1) return fail(-EINVAL, "camera gave no viewfinder configuration");
    lc::StreamConfiguration& sc = config->at(0);
    sc.size.width = static_cast<unsigned int>(opt.width);
    sc.size.height = static_cast<unsigned int>(opt.height);
    sc.bufferCount = static_cast<unsigned int>(opt.buffer_count);
    hal::PixelFormat hf;
    // Prefer a format we convert cheaply, among what the stream offers.
    const lc::PixelFormat preferred[] = {lc::formats::BGR888, lc::formats::RGB888, lc::formats::XRGB8888,
                                         lc::formats::XBGR8888, lc::formats::YUYV, lc::formats::NV12};
    const auto offered = sc.formats().pixelformats();
    for (const auto& p : preferred) {
      bool found = false;
      for (const auto& o : offered) found = found || o == p;
      if (found) {
        sc.pixelFormat = p;
        break;
      }
    }
    const auto status = config->validate();
    if (status == lc::CameraConfiguration::Invalid) return fail(-EINVAL, "camera configuration invalid");
    if (!to_hal_format(sc.pixelFormat, hf))
      return fail(-EINVAL, "unsupported pixel format " + sc.pixelFormat.toString());
    format = hf;
    width = static_cast<int>(sc.size.width);
    height = static_cast<int>(sc.size.height);
    stride0 = sc.stride;
    if (camera->configure(config.get()) < 0) return fail(-EIO, "camera configure failed");
    stream = sc.stream();

    allocator = std::make_unique<lc::FrameBufferAllocator>(camera);
    ret = allocator->allocate(stream);
    if (ret <= 0) return fail(ret < 0 ? ret : -ENOMEM, "buffer allocation failed");
    ret = map_buffers();
    if (ret < 0) return fail(ret, "mmap of frame buffers failed");
    const auto& bufs = allocator->buffers(stream);
    for (std::size_t i = 0; i < bufs.size(); ++i) {
      std::unique_ptr<lc::Request> r = camera->createRequest(i);
      if (!r || r->addBuffer(stream, bufs[i].get()) < 0) return fail(-ENOMEM, "request creation failed");
      requests.push_back(std::move(r));
    }
    rgb.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 0);
    drops.configure(0);
    camera->requestCompleted.connect(this, &Impl::on_complete);
    last_completion_ns.store(monotonic_ns());
    if (camera->start() < 0) return fail(-EIO, "camera start failed");
    running = true;
    ret = queue_all();
    if (ret < 0) return fail(ret, "queueing requests failed");
    return 0;
  }

  bool restart() {
    if (restarts >= static_cast<std::uint64_t>(opt.max_restarts)) {
      error = "camera stalled; restart limit reached";
      return false;
    }
    ++restarts;
    camera->stop();  // completes outstanding requests as cancelled
    running = false;
    drain_queue();
    held = nullptr;
    drops.reset_stream();
    last_completion_ns.store(monotonic_ns());
    if (camera->start() < 0) {
      error = "camera restart failed";
      return false;
    }
    running = true;
    if (queue_all() < 0) {
      error = "re-queueing after restart failed";
      return false;
    }
    return true;
  }

  bool read(hal::RgbdFrame& frame) {
    if (!running) return false;
    if (held) {
      requeue(held);
      held = nullptr;
    }
    const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(opt.read_timeout_ms) * 1000000LL;
    Completed c;
    for (;;) {
      if (queue.try_pop(c)) {
        if (!c.ok) {
          requeue(c.request);
          continue;
        }
        break;
      }
      const std::int64_t now = monotonic_ns();
      if (now - last_completion_ns.load() > static_cast<std::int64_t>(opt.stall_timeout_ms) * 1000000LL) {
        restart();
        return false;
      }
      if (now >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const auto cookie = static_cast<std::size_t>(c.request->cookie());
    if (cookie >= mapped.size()) {
      requeue(c.request);
      return false;
    }
    if (!have_offset) {  // decided once: sensor time -> HAL clock
      const std::int64_t now = monotonic_ns();
      const std::int64_t diff = now - c.sensor_ns;
      clock_offset_ns = (diff > 10000000000LL || diff < -10000000000LL) ? diff : 0;
      have_offset = true;
    }
    hal::SourceImage src;
    src.format = format;
    src.width = width;
    src.height = height;
    src.planes[0] = mapped[cookie].planes[0];
    src.planes[1] = mapped[cookie].planes[1];
    const Status st = hal::convert_to_rgb8(src, rgb.data(), static_cast<std::size_t>(width) * 3, rgb.size());
    requeue(c.request);  // converted: the buffer can be refilled
    if (st != Status::kOk) {
      error = "pixel conversion failed (buffer smaller than the configured format)";
      return false;
    }
    frame.t_ns = c.sensor_ns + clock_offset_ns;
    frame.sequence = c.sequence;
    drops.observe(c.sequence, frame.t_ns);
    frame.colour.format = hal::ColourView::Format::kRGB8;
    frame.colour.data = rgb.data();
    frame.colour.width = width;
    frame.colour.height = height;
    frame.colour.stride_bytes = static_cast<std::size_t>(width) * 3;
    frame.depth = DepthView{};
    frame.intrinsics = opt.intrinsics;
    frame.intrinsics.width = width;
    frame.intrinsics.height = height;
    return true;
  }
};

LibcameraCamera::LibcameraCamera(LibcameraOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
}
LibcameraCamera::~LibcameraCamera() { impl_->teardown(); }
int LibcameraCamera::start() { return impl_->start(); }
void LibcameraCamera::stop() { impl_->teardown(); }
bool LibcameraCamera::read(hal::RgbdFrame& frame) { return impl_->read(frame); }
hal::CameraStats LibcameraCamera::stats() const {
  hal::CameraStats s;
  impl_->drops.fill(s);
  s.restarts = impl_->restarts;
  return s;
}
const char* LibcameraCamera::name() const { return impl_->label.c_str(); }
const std::string& LibcameraCamera::last_error() const { return impl_->error; }
std::uint64_t LibcameraCamera::queue_refused() const { return impl_->queue.refused(); }

}  // namespace objslam::platform
