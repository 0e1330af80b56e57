// gcut-stream -- runs an energy spec on every frame that arrives over LCM (or
// from files, a directory or a video) and publishes the results over LCM.
// See docs/streaming.md.
//
// Threads: the main thread runs LCM (lcm_handle_timeout, 100 ms) or a file
// source thread feeds the queue; one compute thread pops frames, runs the
// spec and publishes results.  Every wait has a timeout and re-checks the stop
// flag set by SIGINT/SIGTERM, so nothing blocks forever; the queue is bounded
// and its policy decides what is dropped.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <dirent.h>
#include <glob.h>
#include <sys/stat.h>
#include <time.h>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "gcut_msgs/frame_t.hpp"
#include "gcut_msgs/param_t.hpp"
#include "gcut_msgs/result_t.hpp"
#include "gcut_msgs/status_t.hpp"

#include "../common/decimal.hpp"
#include "compute.hpp"
#include "msg_decode.h"

namespace {

volatile std::sig_atomic_t g_signal = 0;
std::atomic<bool> g_stop{false};

void on_signal(int s) { g_signal = s; }

bool stopping() { return g_stop.load() || g_signal != 0; }

int64_t now_us()
{
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

double mono_s()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

double thread_cpu_s()
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// ---- options ---------------------------------------------------------------
enum class Policy { DropOldest, KeepLatest, Block };
const char *policy_name(Policy p)
{
    return p == Policy::DropOldest ? "drop-oldest" : p == Policy::KeepLatest ? "keep-latest"
                                                                             : "block";
}

struct Options {
    std::string spec;
    std::string lcm_url;                // "" = LCM default (LCM_DEFAULT_URL or udpm default)
    std::string lcm_out_url;            // "" = same as lcm_url
    std::string in = "GCUT_FRAME", out = "GCUT_RESULT", status = "GCUT_STATUS",
                params = "GCUT_PARAM";
    gcs::ParamList sets;
    bool warm = false;
    int warm_cycles = 0;
    int warm_moves = 0;                 // max-flow moves per warm frame (0: no limit)
    double warm_tol = 0;                // warm frames: stop when warm_window moves gain < tol E
    int warm_window = 4;
    bool profile = false;               // per-stage timings on stderr at exit
    std::string source = "lcm";
    int worker = 0, n_workers = 1;
    Policy policy = Policy::DropOldest;
    bool policy_given = false;
    int queue = 4;
    long max_frames = 0;                // exit after this many results (0: never)
    long max_bytes = 64L << 20;         // largest accepted frame message
    double status_period = 1.0;
    bool quiet = false;
    bool print_engine = false;
};

void usage(FILE *f)
{
    std::fprintf(f,
        "usage: gcut-stream SPEC [--lcm URL] [--lcm-out URL] [--in CHANNEL] [--out CHANNEL]\n"
        "                   [--status CHANNEL] [--params CHANNEL] [--set P=V ...] [--warm-start]\n"
        "                   [--warm-cycles N] [--warm-moves N] [--warm-tolerance T]\n"
        "                   [--warm-window W] [--profile]\n"
        "                   [--source lcm|files:GLOB|dir:PATH|video:PATH] [--worker K/N]\n"
        "                   [--policy drop-oldest|keep-latest|block] [--queue N]\n"
        "                   [--max-frames N] [--max-bytes N] [--status-period S] [--quiet]\n"
        "defaults: --in GCUT_FRAME --out GCUT_RESULT --status GCUT_STATUS --params GCUT_PARAM\n"
        "          --policy drop-oldest --queue 4 (block for files/dir/video and file:// logs)\n");
}

bool parse_long(const char *s, long lo, long hi, long *out)
{
    char *e;
    long v = std::strtol(s, &e, 10);
    if (*s == '\0' || *e != '\0' || v < lo || v > hi) return false;
    *out = v;
    return true;
}

bool parse_set(const std::string &a, gcs::ParamList &sets, std::string &err)
{
    size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0) {
        err = "--set expects P=V, got '" + a + "'";
        return false;
    }
    std::string v = a.substr(eq + 1);
    double d = 0;
    if (v == "true" || v == "on" || v == "yes") d = 1;
    else if (v == "false" || v == "off" || v == "no") d = 0;
    else if (!gcut_fe::parse_decimal(v, &d)) {
        err = "--set " + a + ": value is not a number (decimal; a boolean as true/false, "
              "on/off, yes/no; a choice by its index)";
        return false;
    }
    sets.emplace_back(a.substr(0, eq), d);
    return true;
}

bool parse_args(int argc, char **argv, Options &o, std::string &err)
{
    std::vector<std::string> pos;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        auto val = [&](const char *name) -> const char * {
            if (i + 1 >= argc) {
                err = std::string(name) + " needs a value";
                return nullptr;
            }
            return argv[++i];
        };
        const char *v = nullptr;
        long n;
        if (a == "-h" || a == "--help") { usage(stdout); std::exit(0); }
        else if (a == "--lcm") { if (!(v = val("--lcm"))) return false; o.lcm_url = v; }
        else if (a == "--lcm-out") { if (!(v = val("--lcm-out"))) return false; o.lcm_out_url = v; }
        else if (a == "--in") { if (!(v = val("--in"))) return false; o.in = v; }
        else if (a == "--out") { if (!(v = val("--out"))) return false; o.out = v; }
        else if (a == "--status") { if (!(v = val("--status"))) return false; o.status = v; }
        else if (a == "--params") { if (!(v = val("--params"))) return false; o.params = v; }
        else if (a == "--set") {
            if (!(v = val("--set")) || !parse_set(v, o.sets, err)) return false;
        } else if (a == "--warm-start") o.warm = true;
        else if (a == "--warm-cycles") {
            if (!(v = val("--warm-cycles")) || !parse_long(v, 0, 1000, &n)) {
                err = "--warm-cycles expects 0..1000";
                return false;
            }
            o.warm_cycles = (int)n;
            o.warm = true;
        }
        else if (a == "--warm-moves") {
            if (!(v = val("--warm-moves")) || !parse_long(v, 0, 1000000, &n)) {
                err = "--warm-moves expects 0..1000000";
                return false;
            }
            o.warm_moves = (int)n;
            o.warm = true;
        }
        else if (a == "--warm-tolerance") {
            char *e = nullptr;
            if (!(v = val("--warm-tolerance"))) return false;
            o.warm_tol = std::strtod(v, &e);
            if (*v == '\0' || *e != '\0' || !(o.warm_tol >= 0 && o.warm_tol <= 1)) {
                err = "--warm-tolerance expects a fraction in [0, 1]";
                return false;
            }
            o.warm = true;
        }
        else if (a == "--warm-window") {
            if (!(v = val("--warm-window")) || !parse_long(v, 1, 1024, &n)) {
                err = "--warm-window expects 1..1024 moves";
                return false;
            }
            o.warm_window = (int)n;
        }
        else if (a == "--profile") o.profile = true;
        else if (a == "--quiet") o.quiet = true;
        else if (a == "--print-engine") o.print_engine = true;
        else if (a == "--source") { if (!(v = val("--source"))) return false; o.source = v; }
        else if (a == "--worker") {
            if (!(v = val("--worker"))) return false;
            int k, nw;
            char c;
            if (std::sscanf(v, "%d/%d%c", &k, &nw, &c) != 2 || nw < 1 || nw > 1024 || k < 0 ||
                k >= nw) {
                err = std::string("--worker expects K/N with 0 <= K < N, got '") + v + "'";
                return false;
            }
            o.worker = k;
            o.n_workers = nw;
        } else if (a == "--policy") {
            if (!(v = val("--policy"))) return false;
            std::string p = v;
            if (p == "drop-oldest") o.policy = Policy::DropOldest;
            else if (p == "keep-latest") o.policy = Policy::KeepLatest;
            else if (p == "block") o.policy = Policy::Block;
            else { err = "--policy: unknown policy '" + p + "'"; return false; }
            o.policy_given = true;
        } else if (a == "--queue") {
            if (!(v = val("--queue")) || !parse_long(v, 1, 1024, &n)) {
                err = "--queue expects 1..1024";
                return false;
            }
            o.queue = (int)n;
        } else if (a == "--max-frames") {
            if (!(v = val("--max-frames")) || !parse_long(v, 0, 1L << 40, &n)) {
                err = "--max-frames expects a count";
                return false;
            }
            o.max_frames = n;
        } else if (a == "--max-bytes") {
            if (!(v = val("--max-bytes")) || !parse_long(v, 1024, 1L << 30, &n)) {
                err = "--max-bytes expects 1024..2^30";
                return false;
            }
            o.max_bytes = n;
        } else if (a == "--status-period") {
            if (!(v = val("--status-period"))) return false;
            char *e = nullptr;
            o.status_period = std::strtod(v, &e);
            if (*v == '\0' || *e != '\0' || !(o.status_period > 0.0 && o.status_period <= 86400.0)) {
                err = "--status-period expects a number of seconds in (0, 86400], got '" + std::string(v) + "'";
                return false;
            }
        } else if (!a.empty() && a[0] == '-') {
            err = "unknown option '" + a + "'";
            return false;
        } else pos.push_back(a);
    }
    if (pos.size() != 1) {
        err = pos.empty() ? "missing SPEC" : "more than one SPEC given";
        return false;
    }
    o.spec = pos[0];
    bool live = o.source == "lcm" && o.lcm_url.compare(0, 7, "file://") != 0;
    if (!o.policy_given && !live) o.policy = Policy::Block;
    if (o.policy == Policy::Block && live) {
        err = "--policy block needs a source that can wait (files:, dir:, video: or a file:// log)";
        return false;
    }
    return true;
}

// ---- frames and the queue -------------------------------------------------
struct InImage {
    std::string camera, encoding;
    int camera_id = 0, width = 0, height = 0, stride = 0;
    std::vector<unsigned char> bytes;   // LCM payload (decoded in the compute thread)
    cv::Mat mat;                        // already decoded (file sources), RGB order
};

struct Frame {
    int64_t frame_id = 0, timestamp_us = 0, publish_us = 0, receive_us = 0;
    std::vector<InImage> images;        // in spec input order
};
using FramePtr = std::unique_ptr<Frame>;

class FrameQueue {
public:
    FrameQueue(Policy p, size_t cap) : pol_(p), cap_(p == Policy::KeepLatest ? 1 : cap) {}
    // Returns the number of frames dropped to make room, or -1 when the frame was
    // not queued (block policy, shutting down while waiting for room).
    long push(FramePtr f)
    {
        std::unique_lock<std::mutex> lk(m_);
        long dropped = 0;
        if (pol_ == Policy::Block) {
            while (q_.size() >= cap_ && !stopping())
                nonfull_.wait_for(lk, std::chrono::milliseconds(100));
            if (stopping()) return -1;
        } else {
            while (q_.size() >= cap_) { q_.pop_front(); dropped++; }
        }
        q_.push_back(std::move(f));
        nonempty_.notify_one();
        return dropped;
    }
    // nullptr after timeout_ms, or at once after wake()
    FramePtr pop(int timeout_ms)
    {
        std::unique_lock<std::mutex> lk(m_);
        if (q_.empty() && !woken_)
            nonempty_.wait_for(lk, std::chrono::milliseconds(timeout_ms),
                               [this] { return !q_.empty() || woken_; });
        woken_ = false;
        if (q_.empty()) return nullptr;
        FramePtr f = std::move(q_.front());
        q_.pop_front();
        nonfull_.notify_one();
        return f;
    }
    size_t depth()
    {
        std::lock_guard<std::mutex> lk(m_);
        return q_.size();
    }
    size_t capacity() const { return cap_; }
    // Makes a waiting pop() return now (a parameter change to apply while idle).
    void wake()
    {
        std::lock_guard<std::mutex> lk(m_);
        woken_ = true;
        nonempty_.notify_one();
    }

private:
    Policy pol_;
    size_t cap_;
    bool woken_ = false;
    std::mutex m_;
    std::condition_variable nonempty_, nonfull_;
    std::deque<FramePtr> q_;
};

// ---- the process state ------------------------------------------------------
struct Stream {
    Options o;
    lcm_t *lin = nullptr, *lout = nullptr;
    // --lcm-out file://PATH?mode=w|a: the log is written here, through LCM's
    // eventlog calls, instead of LCM's file provider, whose publish reports
    // success when the write fails (a full disk, /dev/full)
    lcm_eventlog_t *log_out = nullptr;
    std::mutex pub_m;
    std::unique_ptr<gcs::Compute> compute;
    std::unique_ptr<FrameQueue> queue;
    std::atomic<long> received{0}, done{0}, dropped{0}, other{0}, bad{0};
    std::atomic<long> failed{0};         // received frames whose decode or run failed
                                         // or whose result could not be published
    std::atomic<long> unpublished{0};    // of those, results LCM refused to send/write
    std::atomic<long> status_unpublished{0}; // status messages LCM refused
    std::atomic<long> refused{0};        // received, not queued (block policy at shutdown)
    std::atomic<bool> source_failed{false}; // a files/video source could not be read
    std::atomic<bool> input_done{false};
    std::atomic<bool> busy{false};
    std::mutex pend_m;
    std::vector<std::pair<int64_t, gcs::ParamList>> pending;   // param changes
    std::mutex lat_m;
    std::vector<double> lat_ms;          // receipt -> publication, this interval
    long done_at_last = 0;
    double last_status_t = 0;
    std::vector<int64_t> prev_ids;
    std::vector<std::array<double, 14>> prof;   // --profile: one row per frame
};

// --profile: the median, 95th percentile and mean of each stage of a frame.
// Rows: CPU ms of the compute thread per stage (0-8), their sum, wall-clock
// ms of the frame, queue wait and transport, and the move count.
const int prof_n = 14, prof_cpu_stages = 9;
const char *const prof_names[prof_n] = {
    "decode images", "images to arrays + bind", "data costs + weights (spec build)",
    "optimize (expansion moves)", "spec run: start energy, output maps", "labels + outputs read back",
    "result message fill", "encode", "publish", "CPU total of the frame",
    "wall clock decode..publish", "queue wait (wall)", "transport publish->receipt (wall, LCM)",
    "moves"};

void print_profile(const Stream &s)
{
    if (s.prof.empty()) return;
    size_t n = s.prof.size(), skip = n > 3 ? 1 : 0;   // the first frame is start-up
    std::fprintf(stderr, "gcut-stream profile: %zu frames (first skipped); ms per frame, CPU time "
                         "of the compute thread unless marked wall; share of the CPU total\n", n - skip);
    std::fprintf(stderr, "  %-36s %9s %9s %9s %7s\n", "stage", "median", "p95", "mean", "share");
    double total = 0;
    for (size_t i = skip; i < n; i++) total += s.prof[i][prof_cpu_stages];
    for (int k = 0; k < prof_n; k++) {
        std::vector<double> v;
        double sum = 0;
        for (size_t i = skip; i < n; i++) { v.push_back(s.prof[i][k]); sum += s.prof[i][k]; }
        std::sort(v.begin(), v.end());
        double med = v[v.size() / 2], p95 = v[std::min(v.size() - 1, (size_t)(0.95 * (v.size() - 1) + 0.5))];
        double sc = k == prof_n - 1 ? 1.0 : 1e3;
        if (k <= prof_cpu_stages)
            std::fprintf(stderr, "  %-36s %9.2f %9.2f %9.2f %6.1f%%\n", prof_names[k], med * sc, p95 * sc,
                         sum / v.size() * sc, total > 0 ? 100.0 * sum / total : 0.0);
        else
            std::fprintf(stderr, "  %-36s %9.2f %9.2f %9.2f\n", prof_names[k], med * sc, p95 * sc,
                         sum / v.size() * sc);
    }
}

// false when LCM could not send (or write) the message
bool publish_raw(Stream &s, const std::string &ch, const std::vector<unsigned char> &buf)
{
    std::lock_guard<std::mutex> lk(s.pub_m);
    if (s.log_out) {
        lcm_eventlog_event_t e;
        e.eventnum = 0;   // numbered by the call
        e.timestamp = now_us();
        e.channellen = (int32_t)ch.size();
        e.datalen = (int32_t)buf.size();
        e.channel = const_cast<char *>(ch.c_str());
        e.data = const_cast<unsigned char *>(buf.data());
        return lcm_eventlog_write_event(s.log_out, &e) == 0 && std::fflush(s.log_out->f) == 0 &&
               !std::ferror(s.log_out->f);
    }
    return lcm_publish(s.lout, ch.c_str(), buf.data(), (unsigned)buf.size()) == 0;
}

// "file://PATH?mode=w" (or mode=a) -> PATH and "w"; false for any other URL
bool file_log_url(const std::string &url, std::string &path, std::string &mode)
{
    if (url.compare(0, 7, "file://") != 0) return false;
    size_t q = url.find('?');
    path = url.substr(7, q == std::string::npos ? std::string::npos : q - 7);
    mode.clear();
    for (size_t k = q; k != std::string::npos && k < url.size();) {
        size_t e = url.find('&', k + 1);
        std::string kv = url.substr(k + 1, e == std::string::npos ? std::string::npos : e - k - 1);
        if (kv == "mode=w" || kv == "mode=a") mode = kv.substr(5);
        k = e;
    }
    return !path.empty() && !mode.empty();
}

template <class T> std::vector<unsigned char> encode(const T &m)
{
    std::vector<unsigned char> buf((size_t)m.getEncodedSize());
    m.encode(buf.data(), 0, (int)buf.size());
    return buf;
}

double percentile(std::vector<double> v, double q)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    size_t i = (size_t)std::min<double>(v.size() - 1, q * (v.size() - 1) + 0.5);
    return v[i];
}

void send_status(Stream &s, int level, const std::string &code, const std::string &text,
                 int64_t frame_id = -1, const std::string &channel = "")
{
    gcut_msgs::status_t st;
    double t = mono_s();
    st.utime = now_us();
    st.level = (int8_t)level;
    st.code = code;
    st.text = text;
    st.frame_id = frame_id;
    st.channel = channel;
    st.worker = s.o.worker;
    st.n_workers = s.o.n_workers;
    st.frames_received = s.received;
    st.frames_done = s.done;
    st.frames_dropped = s.dropped;
    st.frames_other = s.other;
    st.bad_messages = s.bad;
    st.queue_depth = (int32_t)s.queue->depth();
    st.queue_capacity = (int32_t)s.queue->capacity();
    st.policy = policy_name(s.o.policy);
    st.fps = 0;
    st.latency_ms_median = st.latency_ms_p95 = 0;
    if (code == "heartbeat" || code == "shutdown") {
        std::vector<double> lat;
        {
            std::lock_guard<std::mutex> lk(s.lat_m);
            lat.swap(s.lat_ms);
        }
        double dt = t - s.last_status_t;
        long d = s.done;
        st.fps = dt > 0 ? (d - s.done_at_last) / dt : 0;
        s.done_at_last = d;
        s.last_status_t = t;
        st.latency_ms_median = percentile(lat, 0.5);
        st.latency_ms_p95 = percentile(lat, 0.95);
    }
    if (level >= gcut_msgs::status_t::WARNING && !s.o.quiet)
        std::fprintf(stderr, "gcut-stream: %s: %s\n", code.c_str(), text.c_str());
    if (!publish_raw(s, s.o.status, encode(st))) s.status_unpublished++;
}

void bad_input(Stream &s, const std::string &code, const std::string &text, int64_t fid,
               const std::string &ch)
{
    s.bad++;
    send_status(s, gcut_msgs::status_t::ERROR, code, text, fid, ch);
}

// ---- LCM input --------------------------------------------------------------
bool known_encoding(const std::string &e, int *bpp)
{
    if (e == "gray8") *bpp = 1;
    else if (e == "rgb8" || e == "bgr8") *bpp = 3;
    else if (e == "gray16") *bpp = 2;
    else if (e == "png" || e == "jpeg") *bpp = 0;
    else return false;
    return true;
}

void on_frame(const lcm_recv_buf_t *rbuf, const char *channel, void *ud)
{
    Stream &s = *(Stream *)ud;
    int64_t recv = now_us();
    char err[256];
    static gs_frame_view f;   // only the LCM thread calls this
    if ((long)rbuf->data_size > s.o.max_bytes) {
        bad_input(s, "size", "message of " + std::to_string(rbuf->data_size) +
                                 " bytes exceeds --max-bytes", -1, channel);
        return;
    }
    int rc = gs_decode_frame(rbuf->data, rbuf->data_size, gcut_msgs::frame_t::getHash(), &f, err,
                             sizeof err);
    if (rc != GS_OK) {
        bad_input(s, rc == GS_EHASH ? "hash" : "decode",
                  std::string("frame_t: ") + err, -1, channel);
        return;
    }
    if (s.o.n_workers > 1 &&
        ((f.frame_id % s.o.n_workers) + s.o.n_workers) % s.o.n_workers != s.o.worker) {
        s.other++;
        return;
    }
    const std::vector<std::string> &names = s.compute->inputs();
    FramePtr fr(new Frame);
    fr->frame_id = f.frame_id;
    fr->timestamp_us = f.timestamp_us;
    fr->publish_us = f.publish_us;
    fr->receive_us = recv;
    fr->images.resize(names.size());
    std::vector<int> seen(names.size(), -1);
    std::string fid = "frame " + std::to_string(f.frame_id) + ": ";
    for (int i = 0; i < f.n_images; i++) {
        const gs_image_view &im = f.images[i];
        int k = -1;
        if (im.camera[0]) {
            for (size_t j = 0; j < names.size(); j++)
                if (names[j] == im.camera) k = (int)j;
            if (k < 0) {
                bad_input(s, "camera", fid + "unknown camera '" + im.camera + "' (the spec's "
                          "inputs are " + [&] { std::string a; for (auto &n : names) a += (a.empty() ? "" : ", ") + n; return a; }() + ")",
                          f.frame_id, channel);
                return;
            }
        } else {
            if (im.camera_id < 0 || im.camera_id >= (int)names.size()) {
                bad_input(s, "camera", fid + "camera_id " + std::to_string(im.camera_id) +
                          " out of range", f.frame_id, channel);
                return;
            }
            k = im.camera_id;
        }
        if (seen[k] >= 0) {
            bad_input(s, "camera", fid + "camera '" + names[k] + "' appears twice", f.frame_id,
                      channel);
            return;
        }
        seen[k] = i;
        if (im.frame_id != f.frame_id) {
            bad_input(s, "header", fid + "image frame_id " + std::to_string(im.frame_id) +
                      " differs from the frame's", f.frame_id, channel);
            return;
        }
        int bpp;
        if (!known_encoding(im.encoding, &bpp)) {
            bad_input(s, "encoding", fid + "unknown encoding '" + im.encoding +
                      "' (gray8, rgb8, bgr8, gray16, png, jpeg)", f.frame_id, channel);
            return;
        }
        if (im.width <= 0 || im.height <= 0 || im.width > 32768 || im.height > 32768) {
            bad_input(s, "size", fid + "bad image size " + std::to_string(im.width) + "x" +
                      std::to_string(im.height), f.frame_id, channel);
            return;
        }
        if (bpp == 0 && (long)im.width * im.height > s.o.max_bytes) {
            bad_input(s, "size", fid + names[k] + ": a " + std::to_string(im.width) + "x" +
                      std::to_string(im.height) + " " + im.encoding + " image decodes to more "
                      "pixels than --max-bytes (" + std::to_string(s.o.max_bytes) + ") allows",
                      f.frame_id, channel);
            return;
        }
        if (bpp == 2 && im.stride % 2 != 0) {
            bad_input(s, "size", fid + names[k] + ": gray16 stride " + std::to_string(im.stride) +
                      " is odd (rows of 16-bit samples start at even byte offsets)", f.frame_id, channel);
            return;
        }
        if (bpp > 0) {
            long row = (long)im.width * bpp;
            long need = (long)im.stride * (im.height - 1) + row;
            if (im.stride < row || im.size < need) {
                bad_input(s, "size", fid + names[k] + ": " + std::to_string(im.width) + "x" +
                          std::to_string(im.height) + " " + im.encoding + " with stride " +
                          std::to_string(im.stride) + " needs " + std::to_string(need) +
                          " bytes, message has " + std::to_string(im.size),
                          f.frame_id, channel);
                return;
            }
        }
        InImage &d = fr->images[k];
        d.camera = names[k];
        d.encoding = im.encoding;
        d.camera_id = im.camera_id;
        d.width = im.width;
        d.height = im.height;
        d.stride = im.stride;
        d.bytes.assign(im.data, im.data + im.size);
    }
    for (size_t j = 0; j < names.size(); j++)
        if (seen[j] < 0) {
            bad_input(s, "camera", fid + "camera '" + names[j] + "' missing", f.frame_id,
                      channel);
            return;
        }
    s.received++;
    long d = s.queue->push(std::move(fr));
    if (d < 0) s.refused++;
    else if (d) s.dropped += d;
}

void on_param(const lcm_recv_buf_t *rbuf, const char *channel, void *ud)
{
    Stream &s = *(Stream *)ud;
    char err[256];
    static gs_param_view p;
    int rc = gs_decode_param(rbuf->data, rbuf->data_size, gcut_msgs::param_t::getHash(), &p,
                             err, sizeof err);
    if (rc != GS_OK) {
        bad_input(s, rc == GS_EHASH ? "hash" : "decode", std::string("param_t: ") + err, -1,
                  channel);
        return;
    }
    gcs::ParamList l;
    for (int i = 0; i < p.n; i++) l.emplace_back(p.names[i], p.values[i]);
    bool flood = false;
    {
        std::lock_guard<std::mutex> lk(s.pend_m);
        // bounded: a flood of changes while one frame computes keeps the newest 64
        if (s.pending.size() >= 64) {
            s.pending.erase(s.pending.begin());
            flood = true;
        }
        s.pending.emplace_back(p.seq, l);
    }
    if (s.queue) s.queue->wake();    // an idle compute thread applies it now
    if (flood)
        send_status(s, gcut_msgs::status_t::WARNING, "param",
                    "more than 64 parameter changes pending: the oldest was discarded", p.seq,
                    channel);
}

// ---- decoding images ----------------------------------------------------------
// Width and height from a PNG's IHDR or a JPEG's SOF marker, without decoding;
// false if the bytes do not say (then the decoder decides).  Lets a compressed
// image whose size disagrees with its header be refused before it is expanded
// (a 250 KB PNG can decode to gigabytes).
bool peek_dims(const std::vector<unsigned char> &b, long *w, long *h)
{
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    size_t n = b.size(), i;
    if (n >= 24 && std::memcmp(b.data(), png, 8) == 0 && std::memcmp(b.data() + 12, "IHDR", 4) == 0) {
        *w = ((long)b[16] << 24) | ((long)b[17] << 16) | ((long)b[18] << 8) | b[19];
        *h = ((long)b[20] << 24) | ((long)b[21] << 16) | ((long)b[22] << 8) | b[23];
        return true;
    }
    if (n < 4 || b[0] != 0xFF || b[1] != 0xD8) return false;
    for (i = 2; i + 9 < n;) {              // JPEG markers: FF xx, length (big endian)
        if (b[i] != 0xFF) return false;
        unsigned m = b[i + 1];
        if (m == 0xFF) { i++; continue; }  // fill byte
        if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) { i += 2; continue; }
        size_t len = ((size_t)b[i + 2] << 8) | b[i + 3];
        if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
            *h = ((long)b[i + 5] << 8) | b[i + 6];
            *w = ((long)b[i + 7] << 8) | b[i + 8];
            return true;
        }
        if (len < 2) return false;
        i += 2 + len;
    }
    return false;
}

bool decode_image(InImage &im, cv::Mat &out, std::string &err)
{
    if (!im.mat.empty()) { out = im.mat; return true; }
    const std::string &e = im.encoding;
    if (e == "png" || e == "jpeg") {
        long pw, ph;
        if (peek_dims(im.bytes, &pw, &ph) && (pw != im.width || ph != im.height)) {
            err = im.camera + ": " + e + " data is " + std::to_string(pw) + "x" + std::to_string(ph) +
                  ", header says " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                  " (not decoded)";
            return false;
        }
        cv::Mat m = cv::imdecode(im.bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
        if (m.empty()) { err = im.camera + ": cannot decode " + e + " data"; return false; }
        if (m.cols != im.width || m.rows != im.height) {
            err = im.camera + ": " + e + " image is " + std::to_string(m.cols) + "x" +
                  std::to_string(m.rows) + ", header says " + std::to_string(im.width) + "x" +
                  std::to_string(im.height);
            return false;
        }
        if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2RGB);
        else if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
        out = m;
        return true;
    }
    int type = e == "gray8" ? CV_8UC1 : e == "gray16" ? CV_16UC1 : CV_8UC3;
    cv::Mat m(im.height, im.width, type, im.bytes.data(), (size_t)im.stride);
    out = m.clone();
    if (e == "bgr8") cv::cvtColor(out, out, cv::COLOR_BGR2RGB);
    // gray16 is little-endian on the wire; this host is too (x86/ARM), checked:
    uint16_t one = 1;
    if (e == "gray16" && *(unsigned char *)&one == 0)
        for (int y = 0; y < out.rows; y++) {
            uint16_t *r = out.ptr<uint16_t>(y);
            for (int x = 0; x < out.cols; x++) r[x] = (uint16_t)((r[x] >> 8) | (r[x] << 8));
        }
    return true;
}

// ---- the compute thread ----------------------------------------------------------
void apply_pending(Stream &s)
{
    std::vector<std::pair<int64_t, gcs::ParamList>> p;
    {
        std::lock_guard<std::mutex> lk(s.pend_m);
        p.swap(s.pending);
    }
    for (auto &ch : p) {
        std::string code, err;
        if (s.compute->set_params(ch.second, code, err)) {
            std::string t;
            for (auto &kv : ch.second)
                t += (t.empty() ? "" : " ") + kv.first + "=" + std::to_string(kv.second);
            send_status(s, gcut_msgs::status_t::INFO, "param", "applied " + t, ch.first,
                        s.o.params);
        } else {
            bad_input(s, code, "param_t seq " + std::to_string(ch.first) + ": " + err +
                      " (message ignored)", ch.first, s.o.params);
        }
    }
}

// One frame: decode, run, publish.  Returns false after reporting a failure.
bool compute_frame(Stream &s, Frame *f)
{
    double t0 = mono_s(), c0 = thread_cpu_s();
    int64_t w0 = now_us();
    std::vector<cv::Mat> imgs(f->images.size());
    std::string err;
    bool ok = true;
    for (size_t i = 0; i < imgs.size() && ok; i++) ok = decode_image(f->images[i], imgs[i], err);
    if (!ok) {
        bad_input(s, "image", "frame " + std::to_string(f->frame_id) + ": " + err,
                  f->frame_id, s.o.in);
        return false;
    }
    double t1 = mono_s();
    double c1 = thread_cpu_s();
    gcs::ComputeResult r;
    if (!s.compute->run(imgs, s.o.warm, r, err)) {
        bad_input(s, "compute", "frame " + std::to_string(f->frame_id) + ": " + err,
                  f->frame_id, s.o.in);
        return false;
    }
    double t2 = mono_s();
    double c2 = thread_cpu_s();
    std::string note = s.compute->take_notice();
    if (!note.empty()) send_status(s, gcut_msgs::status_t::INFO, "warm-start", note, f->frame_id);
    gcut_msgs::result_t m;
    m.frame_id = f->frame_id;
    m.timestamp_us = f->timestamp_us;
    m.input_publish_us = f->publish_us;
    m.receive_us = f->receive_us;
    m.spec = s.compute->spec_name();
    m.worker = s.o.worker;
    m.n_workers = s.o.n_workers;
    m.width = r.width;
    m.height = r.height;
    m.quantity = r.quantity;
    m.units = r.units;
    m.scale = r.scale;
    m.n_pixels = r.width * r.height;
    m.map = std::move(r.map);
    m.valid.assign(r.valid.begin(), r.valid.end());
    m.energy = r.energy;
    m.warm_start = r.warm_start;
    m.seconds_decode = t1 - t0;
    m.seconds_compute = t2 - t1;
    m.cpu_seconds_compute = c2 - c1;
    m.seconds_costs = r.t_costs;
    m.seconds_optimize = r.t_optimize;
    m.moves = r.moves;
    m.start_energy = r.warm_start ? r.start_energy : std::nan("");
    m.n_params = (int32_t)r.params.size();
    for (auto &kv : r.params) {
        m.param_names.push_back(kv.first);
        m.param_values.push_back(kv.second);
    }
    double c3 = thread_cpu_s();
    m.publish_us = now_us();
    m.seconds_total = (m.publish_us - f->receive_us) * 1e-6;
    std::vector<unsigned char> buf = encode(m);
    double c4 = thread_cpu_s();
    if (!publish_raw(s, s.o.out, buf)) {
        // the result is lost: a failed frame, and the exit status says so
        s.unpublished++;
        send_status(s, gcut_msgs::status_t::ERROR, "publish",
                    "frame " + std::to_string(f->frame_id) + ": the result (" +
                        std::to_string(buf.size()) + " bytes) could not be published on " + s.o.out,
                    f->frame_id, s.o.out);
        return false;
    }
    double c5 = thread_cpu_s(), t5 = mono_s();
    if (s.o.profile) {
        std::lock_guard<std::mutex> lk(s.lat_m);
        if (s.prof.size() < 100000)
            s.prof.push_back({c1 - c0, r.t_convert, r.t_costs, r.t_optimize, r.t_run_other,
                              r.t_outputs, c3 - c2, c4 - c3, c5 - c4, c5 - c0, t5 - t0,
                              (w0 - f->receive_us) * 1e-6,
                              (f->receive_us - f->publish_us) * 1e-6, (double)r.moves});
    }
    {
        std::lock_guard<std::mutex> lk(s.lat_m);
        if (s.lat_ms.size() < 100000) s.lat_ms.push_back(m.seconds_total * 1e3);
    }
    return true;
}

void compute_loop(Stream &s)
{
    while (!stopping()) {
        apply_pending(s);
        FramePtr f = s.queue->pop(100);
        if (!f) {
            if (s.input_done && s.queue->depth() == 0) break;
            continue;
        }
        apply_pending(s);   // changes that arrived while pop() waited apply to this frame
        s.busy = true;
        bool ok = false;
        try {
            ok = compute_frame(s, f.get());
        } catch (const std::exception &e) {
            // OpenCV and the standard library throw (cv::Exception, std::bad_alloc):
            // the frame is lost, the process carries on
            bad_input(s, "compute", "frame " + std::to_string(f->frame_id) + ": " + e.what(),
                      f->frame_id, s.o.in);
        }
        if (!ok) {
            s.failed++;
            s.busy = false;
            continue;
        }
        long d = ++s.done;
        s.busy = false;
        if (s.o.max_frames > 0 && d >= s.o.max_frames) g_stop = true;
    }
}

// ---- file, directory and video sources -------------------------------------------
bool has_camera_placeholder(const std::string &p) { return p.find("{camera}") != std::string::npos; }

std::string subst_camera(std::string p, const std::string &cam)
{
    size_t i;
    while ((i = p.find("{camera}")) != std::string::npos) p.replace(i, 8, cam);
    return p;
}

std::vector<std::string> glob_sorted(const std::string &pat)
{
    std::vector<std::string> v;
    glob_t g;
    if (glob(pat.c_str(), 0, nullptr, &g) == 0)
        for (size_t i = 0; i < g.gl_pathc; i++) v.push_back(g.gl_pathv[i]);
    globfree(&g);
    std::sort(v.begin(), v.end());
    return v;
}

std::vector<std::string> list_dir(const std::string &d)
{
    std::vector<std::string> v;
    DIR *dp = opendir(d.c_str());
    if (!dp) return v;
    while (struct dirent *e = readdir(dp)) {
        std::string n = e->d_name;
        if (n[0] == '.') continue;
        std::string full = d + "/" + n;
        struct stat st;
        if (stat(full.c_str(), &st) == 0 && S_ISREG(st.st_mode)) v.push_back(full);
    }
    closedir(dp);
    std::sort(v.begin(), v.end());
    return v;
}

bool is_dir(const std::string &p)
{
    struct stat st;
    return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

cv::Mat to_rgb(const cv::Mat &m)
{
    cv::Mat o;
    if (m.channels() == 3) cv::cvtColor(m, o, cv::COLOR_BGR2RGB);
    else if (m.channels() == 4) cv::cvtColor(m, o, cv::COLOR_BGRA2RGB);
    else o = m;
    return o;
}

void push_source_frame(Stream &s, int64_t id, std::vector<cv::Mat> mats)
{
    FramePtr fr(new Frame);
    fr->frame_id = id;
    fr->timestamp_us = fr->publish_us = fr->receive_us = now_us();
    const auto &names = s.compute->inputs();
    fr->images.resize(mats.size());
    for (size_t j = 0; j < mats.size(); j++) {
        fr->images[j].camera = names[j];
        fr->images[j].mat = to_rgb(mats[j]);
    }
    if (s.o.n_workers > 1 && id % s.o.n_workers != s.o.worker) { s.other++; return; }
    s.received++;
    long d = s.queue->push(std::move(fr));
    if (d < 0) s.refused++;
    else if (d) s.dropped += d;
}

// Lists, for each spec input, its image files; false + err if impossible.
bool source_files(Stream &s, std::vector<std::vector<std::string>> &lists, std::string &err)
{
    const auto &names = s.compute->inputs();
    std::string kind = s.o.source.substr(0, s.o.source.find(':'));
    std::string arg = s.o.source.substr(s.o.source.find(':') + 1);
    for (const auto &n : names) {
        std::vector<std::string> v;
        if (kind == "files") {
            if (names.size() > 1 && !has_camera_placeholder(arg)) {
                err = "files:GLOB needs {camera} in GLOB for a spec with several inputs";
                return false;
            }
            v = glob_sorted(subst_camera(arg, n));
        } else {
            v = names.size() > 1 || is_dir(arg + "/" + n) ? list_dir(arg + "/" + n) : list_dir(arg);
        }
        if (v.empty()) {
            err = "source " + s.o.source + ": no files for input '" + n + "'";
            return false;
        }
        lists.push_back(v);
    }
    return true;
}

void file_source_loop(Stream &s, std::vector<std::vector<std::string>> lists)
{
    size_t n = lists[0].size();
    for (auto &l : lists) n = std::min(n, l.size());
    for (size_t i = 0; i < n && !stopping(); i++) {
        if (s.o.n_workers > 1 && (long)i % s.o.n_workers != s.o.worker) { s.other++; continue; }
        std::vector<cv::Mat> mats;
        bool ok = true;
        for (auto &l : lists) {
            cv::Mat m = cv::imread(l[i], cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
            if (m.empty()) {
                bad_input(s, "source", "cannot read image " + l[i], (int64_t)i, "");
                ok = false;
                break;
            }
            mats.push_back(m);
        }
        if (ok) push_source_frame(s, (int64_t)i, mats);
    }
    s.input_done = true;
}

void video_source_loop(Stream &s, std::string path)
{
    const auto &names = s.compute->inputs();
    std::vector<std::unique_ptr<cv::VideoCapture>> caps;
    bool split = false;
    if (has_camera_placeholder(path)) {
        for (auto &n : names) caps.emplace_back(new cv::VideoCapture(subst_camera(path, n)));
    } else {
        caps.emplace_back(new cv::VideoCapture(path));
        split = names.size() > 1;   // side-by-side frames, one part per input
    }
    for (auto &c : caps)
        if (!c->isOpened()) {
            send_status(s, gcut_msgs::status_t::ERROR, "source", "cannot open video " + path);
            s.source_failed = true;
            s.input_done = true;
            return;
        }
    for (int64_t id = 0; !stopping(); id++) {
        std::vector<cv::Mat> mats;
        bool ok = true;
        for (auto &c : caps) {
            cv::Mat m;
            if (!c->read(m) || m.empty()) { ok = false; break; }
            mats.push_back(m.clone());
        }
        if (!ok) break;
        if (split) {
            cv::Mat m = mats[0];
            mats.clear();
            int pw = m.cols / (int)names.size();
            for (size_t j = 0; j < names.size(); j++)
                mats.push_back(m(cv::Rect((int)j * pw, 0, pw, m.rows)).clone());
        }
        push_source_frame(s, id, mats);
    }
    s.input_done = true;
}

}  // namespace

int main(int argc, char **argv)
{
    Stream s;
    std::string err;
    if (!parse_args(argc, argv, s.o, err)) {
        std::fprintf(stderr, "gcut-stream: %s\n", err.c_str());
        usage(stderr);
        return 2;
    }
    s.compute = gcs::make_compute(s.o.spec, s.o.sets, err);
    if (!s.compute) {
        std::fprintf(stderr, "gcut-stream: %s\n", err.c_str());
        return 1;
    }
    if (s.o.print_engine) {
        std::printf("%s", s.compute->engine().c_str());
        for (auto &n : s.compute->inputs()) std::printf(" %s", n.c_str());
        std::printf("\n");
        return 0;
    }
    if (!s.o.quiet && s.compute->engine() != "spec")
        std::fprintf(stderr, "gcut-stream: note: libgcut has no spec API yet; %s runs on the "
                     "built-in stereo model (%s)\n", s.o.spec.c_str(), s.compute->engine().c_str());
    s.compute->set_warm_cycles(s.o.warm_cycles);
    s.compute->set_warm_moves(s.o.warm_moves);
    s.compute->set_warm_tolerance(s.o.warm_tol, s.o.warm_window);
    s.queue.reset(new FrameQueue(s.o.policy, (size_t)s.o.queue));
    bool lcm_source = s.o.source == "lcm";
    std::string kind = s.o.source.substr(0, s.o.source.find(':'));
    if (!lcm_source && kind != "files" && kind != "dir" && kind != "video") {
        std::fprintf(stderr, "gcut-stream: unknown --source '%s'\n", s.o.source.c_str());
        return 2;
    }
    if (lcm_source && s.o.lcm_url.compare(0, 7, "file://") == 0 && s.o.lcm_out_url.empty() &&
        s.o.lcm_url.find("mode=w") == std::string::npos && s.o.lcm_url.find("mode=a") == std::string::npos) {
        std::fprintf(stderr, "gcut-stream: --lcm '%s' reads a log: give --lcm-out URL for the results "
                     "and statuses (they cannot be published into a log opened for reading)\n",
                     s.o.lcm_url.c_str());
        return 2;
    }
    s.lin = lcm_create(s.o.lcm_url.empty() ? nullptr : s.o.lcm_url.c_str());
    if (!s.lin) {
        std::fprintf(stderr, "gcut-stream: cannot open LCM '%s'\n", s.o.lcm_url.c_str());
        return 1;
    }
    s.lout = s.lin;
    std::string log_path, log_mode;
    if (!s.o.lcm_out_url.empty() && file_log_url(s.o.lcm_out_url, log_path, log_mode)) {
        s.log_out = lcm_eventlog_create(log_path.c_str(), log_mode.c_str());
        if (!s.log_out) {
            std::fprintf(stderr, "gcut-stream: cannot open LCM log '%s' for writing: %s\n",
                         log_path.c_str(), std::strerror(errno));
            lcm_destroy(s.lin);
            return 1;
        }
    } else if (!s.o.lcm_out_url.empty()) {
        s.lout = lcm_create(s.o.lcm_out_url.c_str());
        if (!s.lout) {
            std::fprintf(stderr, "gcut-stream: cannot open LCM '%s'\n", s.o.lcm_out_url.c_str());
            lcm_destroy(s.lin);
            return 1;
        }
    }
    std::vector<std::vector<std::string>> lists;
    if (kind == "files" || kind == "dir") {
        if (!source_files(s, lists, err)) {
            std::fprintf(stderr, "gcut-stream: %s\n", err.c_str());
            return 1;
        }
    }
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    lcm_subscription_t *sub_in = nullptr;
    if (lcm_source) sub_in = lcm_subscribe(s.lin, s.o.in.c_str(), on_frame, &s);
    lcm_subscription_t *sub_par = lcm_subscribe(s.lin, s.o.params.c_str(), on_param, &s);
    s.last_status_t = mono_s();
    send_status(s, gcut_msgs::status_t::INFO, "start",
                "gcut-stream " + s.compute->spec_name() + " engine=" + s.compute->engine() +
                    " source=" + s.o.source + " policy=" + policy_name(s.o.policy) +
                    " queue=" + std::to_string(s.queue->capacity()) +
                    (s.o.warm ? " warm-start" : ""));

    std::thread worker([&s] { compute_loop(s); });
    std::thread source;
    if (kind == "files" || kind == "dir") source = std::thread([&s, lists] { file_source_loop(s, lists); });
    else if (kind == "video") source = std::thread([&s] { video_source_loop(s, s.o.source.substr(6)); });

    bool lcm_ok = true;
    while (!stopping()) {
        if (s.input_done && s.queue->depth() == 0 && !s.busy) {
            // worker exits by itself once the queue is drained
            if (s.queue->depth() == 0) break;
        }
        if (lcm_ok) {
            int rc = lcm_handle_timeout(s.lin, 100);
            if (rc < 0) {
                // end of a file:// log (or a provider error): no more input.
                lcm_ok = false;
                if (lcm_source) s.input_done = true;
            }
        } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        if (mono_s() - s.last_status_t >= s.o.status_period)
            send_status(s, gcut_msgs::status_t::INFO, "heartbeat", "");
    }
    g_stop = true;
    worker.join();
    if (source.joinable()) source.join();
    apply_pending(s);
    // received = done + dropped + failed + left (queued, or refused by a full block
    // queue while stopping)
    size_t left = s.queue->depth() + (size_t)s.refused;
    bool at_limit = s.o.max_frames > 0 && s.done >= s.o.max_frames;
    std::string why = g_signal ? std::string("signal ") + std::to_string((int)g_signal)
                      : at_limit ? "frame limit reached"
                      : s.source_failed ? "source failed" : "end of input";
    send_status(s, gcut_msgs::status_t::INFO, "shutdown",
                why + "; " + std::to_string(left) + " queued frame(s) not computed; " +
                    std::to_string((long)s.failed) + " frame(s) failed (" +
                    std::to_string((long)s.unpublished) + " result(s) not published)");
    if (sub_in) lcm_unsubscribe(s.lin, sub_in);
    lcm_unsubscribe(s.lin, sub_par);
    if (s.log_out) {
        lcm_eventlog_destroy(s.log_out);   // every message was flushed when written
    } else if (s.lout != s.lin) {
        lcm_destroy(s.lout);
    }
    lcm_destroy(s.lin);
    if (s.o.profile) print_profile(s);
    if (!s.o.quiet)
        std::fprintf(stderr, "gcut-stream: %s; received=%ld done=%ld dropped=%ld failed=%ld "
                     "left=%ld other=%ld bad=%ld unpublished=%ld\n",
                     why.c_str(), (long)s.received, (long)s.done, (long)s.dropped, (long)s.failed,
                     (long)left, (long)s.other, (long)s.bad, (long)s.unpublished);
    if (s.unpublished > 0 || s.status_unpublished > 0)   // even with --quiet: why the exit status is 1
        std::fprintf(stderr, "gcut-stream: %ld result(s) and %ld status message(s) could not be "
                     "published\n", (long)s.unpublished, (long)s.status_unpublished);
    return s.source_failed || s.unpublished > 0 || s.status_unpublished > 0 ? 1 : 0;
}
