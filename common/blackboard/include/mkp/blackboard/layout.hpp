#pragma once
// The blackboard's shared-memory layout. Three segments per session:
//  - the state segment, written by the server only and mapped read-only by everyone else: the
//    static scene, the dynamic state (seqlock), the agent registry (seqlock), per-channel wake
//    words and attach answers, command results;
//  - the mailbox segment, writable by agents and control clients: attach requests, one mailbox per
//    channel, the command queue. The server validates everything it reads from it;
//  - the model segment, written by the server before the state is published, read-only for
//    everyone else: the environment's collision model (its own versioned layout, see
//    mkp/collision/environment_model.hpp).
// Every type here lives in shared memory: trivially copyable, standard layout, fixed size, no
// pointers (offsets from the segment base instead). Fields touched concurrently are plain integers
// accessed through std::atomic_ref, so the structs stay PODs.

#include <pthread.h>

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "mkp/state/state.hpp"

namespace mkp::bb {

inline constexpr std::uint64_t kStateMagic = 0x4d4b505354415445ULL;  // "MKPSTATE"
inline constexpr std::uint64_t kMboxMagic = 0x4d4b504d424f5845ULL;   // "MKPMBOXE"
// Bumped with every change of any type below (each one's size is pinned at the end of the file).
// 2: agents' proposals in the mailbox post; obstacle names of 128 bytes and vertex ranges.
// 3: the standing spot (state and proposals); the task's viewing distance in the static scene.
// 4: trunk headings for the intermediate targets and the spot (state and proposals).
// 5: solids, surfaces and hollows: per triangle whether it bounds a solid, per obstacle its kind;
//    the part the scene's target lies on.
// 6: the session's collision model, a third segment (mkp.<session>.model): its size and hash in
//    the static scene.
// 7: the body (trunk flexion, pelvis drop, the arms' joints, the posture class) and the task's
//    parts (see the target, reach a point with a hand) in the state; 24 contribution components;
//    posture proposals; commands of eight arguments (a reach: point, tolerance, hand, approach).
// 8: the meshes live in the model segment only: the state segment keeps the obstacle records
//    (their ranges index the model's vertices and triangles) and no copy of the triangles.
// 9: a model mapped from the disk cache gets no segment: the static scene holds the server's
//    descriptor of its file (clients map /proc/<server pid>/fd/<n>).
inline constexpr std::uint32_t kLayoutVersion = 9;

inline constexpr std::size_t kMaxAgents = 16;    // logical agents (registry entries)
inline constexpr std::size_t kMaxChannels = 32;  // attached processes (a swap briefly needs two)
inline constexpr std::size_t kNameLen = 32;
inline constexpr std::size_t kObstacleNameLen = 128;  // CAD part paths ("bay/rack_2/panel")
inline constexpr std::size_t kPathLen = 256;
inline constexpr std::size_t kVersionLen = 32;
inline constexpr std::size_t kMessageLen = 192;
inline constexpr std::size_t kCommandRing = 32;
inline constexpr std::size_t kResultRing = 32;
inline constexpr std::size_t kCacheLine = 64;

/// Two seqlocked copies of T: the writer fills the copy readers are not pointed at, then flips
/// `latest`. A reader is only disturbed when the writer laps it twice, so a server publishing at
/// full speed cannot starve readers the way a single seqlock would.
template <class T>
struct DoubleBuffered {
  std::uint64_t latest;  // index of the newest complete copy, in bit 0; counts publications
  std::uint64_t seq[2];
  T copy[2];
};

enum class AgentState : std::uint32_t { kEmpty = 0, kWaiting, kWorking, kPaused, kDead };

/// One registry entry: a logical agent (slot) that survives restarts and swaps of its process.
struct AgentEntry {
  char name[kNameLen];
  char binary[kPathLen];
  char version[kVersionLen];
  std::int32_t pid;
  std::uint32_t state;       // AgentState
  std::uint32_t rate;        // λ_i
  std::uint32_t channel;     // channel of the active process, kMaxChannels when none
  std::uint64_t generation;  // bumped at every (re)attach and swap
  std::uint64_t heartbeat_ns;
  std::uint64_t activations, late, rejected;
  double mean_us, max_us;
  std::uint32_t successor_channel;  // kMaxChannels when no swap is pending
  std::uint32_t spawned;            // 1 when the server started the process
};

struct Registry {
  AgentEntry agents[kMaxAgents];
  std::uint32_t count;
  std::uint32_t pad;
};

/// Server → process: the tick a channel's process is due at. Processes sleep on the header's
/// `wake_word` with their channel's bit (FUTEX_WAIT_BITSET), so one syscall wakes all due agents.
struct alignas(kCacheLine) ChannelWake {
  std::uint64_t tick;
  std::uint64_t pad;
};
static_assert(kMaxChannels <= 32, "one futex bitset bit per channel");

enum class ChannelStatus : std::uint32_t { kFree = 0, kActive, kStandby, kRetired, kRejected };

/// Server → process: the answer to an attach request.
struct alignas(kCacheLine) ChannelAnswer {
  std::uint64_t answered_seq;  // equals the request's seq once answered
  std::uint32_t status;        // ChannelStatus
  std::uint32_t agent;         // registry index
  std::uint64_t generation;
  char message[kMessageLen];
};

struct alignas(kCacheLine) CommandResult {
  std::uint64_t id;
  std::int32_t ok;
  std::int32_t pad;
  char message[kMessageLen];
};

struct ObstacleRecord {
  char name[kObstacleNameLen];
  char kind[16];
  std::uint64_t first_triangle;
  std::uint64_t triangle_count;
  std::uint64_t first_vertex;  // the obstacle's vertices are contiguous in the model's array,
  std::uint64_t vertex_count;  // so its mesh comes back exactly as it was read (bb::sceneOf)
  // What containment sees of it (mkp::mesh::ShellKind: 0 solid, 1 surface, 2 hollow; 255 its
  // components differ), and the scene's override (0 none, 1 "solid": true, 2 false).
  std::uint8_t shell_kind;
  std::uint8_t solid_override;
  std::uint8_t pad[6];
};

/// The static scene, written once before the segment is published.
struct StaticScene {
  char name[64];
  char source[kPathLen];
  char target_part[kObstacleNameLen];  // the obstacle the scene's target lies on ("": none)
  double stature;
  double start[4];        // x, y, θ, z
  double head_limits[6];  // α min/max, β min/max, θ_b min/max (rad)
  double cone_min, cone_max;
  std::uint32_t cone_facets;
  std::uint32_t obstacle_count;
  double standing_distance;
  double viewing_min, viewing_max;  // the task's eye-target viewing distance (m)
  // The scene's vertices and triangles, all in the model segment (its mesh, in obstacle order).
  std::uint64_t vertex_count, triangle_count;
  std::uint64_t obstacles_offset;  // from the segment base
  // The collision model segment (mkp/collision/environment_model.hpp), built once by the server
  // and mapped read-only by every agent and viewer: its size and its geometry hash.
  std::uint64_t model_bytes;
  std::uint64_t model_hash;
  // -1: the model is the segment mkp.<session>.model; else the server's open descriptor of the
  // cached model file it mapped (no segment: clients map /proc/<server_pid>/fd/<model_file_fd>).
  std::int32_t model_file_fd;
  std::uint32_t pad_model;
};

struct alignas(kCacheLine) StateHeader {
  std::uint64_t magic;
  std::uint32_t layout_version;
  std::uint32_t ready;  // 1 once everything below is initialised
  std::uint64_t total_size;
  char session[64];
  std::int32_t server_pid;
  std::uint32_t run_status;           // RunStatus, also mirrored in the state
  std::uint64_t server_heartbeat_ns;  // CLOCK_MONOTONIC
  std::uint32_t wake_word;            // futex word: bumped at every wake, see ChannelWake
  std::uint32_t pad1;
  DoubleBuffered<DynamicState> state;
  DoubleBuffered<Registry> registry;
  ChannelWake wake[kMaxChannels];
  ChannelAnswer answers[kMaxChannels];
  std::uint32_t result_seq;  // futex word, bumped per command result
  std::uint32_t pad2;
  std::uint64_t command_read;  // the server's cursor in the mailbox segment's command ring
  CommandResult results[kResultRing];
  StaticScene scene;
  std::uint32_t mode;  // 0 lockstep, 1 realtime
  std::uint32_t hz;
  std::uint64_t spin_ns;  // how long waiters yield-spin before they sleep (0: sleep at once)
  // The server's solve predicate, so that every reader agrees on "solved" (SolveKind; with kTask
  // and kStill, the ticks of stillness it needs).
  std::uint32_t solve_kind;
  std::uint32_t solve_still_ticks;
};

enum class SolveKind : std::uint32_t { kNone = 0, kStill, kTask };

struct AttachRequest {
  std::uint64_t seq;  // bumped by the process for each request
  char name[kNameLen];
  char binary[kPathLen];
  char version[kVersionLen];
  std::int32_t pid;
  std::uint32_t rate;  // for a slot the server does not know yet
  std::uint32_t paused;
  std::uint32_t successor;  // 1: take the slot over from a live process at a tick boundary
};

struct MailboxPost {
  std::uint64_t tick;
  std::uint64_t generation;
  Contribution c;
  double compute_us;
  Proposals proposals;
};

struct alignas(kCacheLine) Channel {
  pthread_mutex_t liveness;  // robust; held by the attached process for its whole life
  AttachRequest request;
  std::uint64_t post_seq;  // seqlock over `post`
  MailboxPost post;
  std::uint64_t heartbeat_ns;
};

enum class CommandKind : std::uint32_t {
  kNone = 0,
  kPause,
  kResume,
  kRate,
  kDeltaPos,
  kDeltaOr,
  kTarget,
  kWaypointAdd,
  kWaypointClear,
  kSwap,
  kStop,
  kPauseAll,
  kResumeAll,
  kReach,      // args: x, y, z, tolerance, hand (mkp::scene::Hand), approach x, y, z (0: none)
  kReachClear  // the task asks no reach any more
};

struct Command {
  std::uint64_t id;
  std::uint32_t kind;  // CommandKind
  std::uint32_t pad;
  char agent[kNameLen];
  double args[8];
  char path[kPathLen];
};

struct alignas(kCacheLine) MboxHeader {
  std::uint64_t magic;
  std::uint32_t layout_version;
  std::uint32_t ready;
  std::uint64_t total_size;
  pthread_mutex_t attach_mutex;   // robust
  pthread_mutex_t command_mutex;  // robust
  std::uint32_t doorbell;         // futex word: bumped after each post, command or attach
  std::uint32_t server_waiting;   // 1 while the server sleeps on the doorbell
  std::uint32_t outstanding;      // posts the server still waits for this tick (a hint only)
  std::uint32_t pad0;
  std::uint32_t attach_seq;   // bumped after each attach request
  std::uint32_t command_seq;  // futex-free counter, bumped after each queued command
  std::uint64_t command_next_id;
  std::uint64_t command_write;  // commands [StateHeader::command_read, write) are pending
  Command commands[kCommandRing];
  Channel channels[kMaxChannels];
};

// Shared-memory discipline: no hidden pointers, no constructors that would have to run in the
// other process, identical layout in every process that maps the segment.
#define MKP_SHM_TYPE(T)                                                             \
  static_assert(std::is_trivially_copyable_v<T>, #T " must be trivially copyable"); \
  static_assert(std::is_standard_layout_v<T>, #T " must be standard layout")
MKP_SHM_TYPE(Contribution);
MKP_SHM_TYPE(DynamicState);
MKP_SHM_TYPE(AgentEntry);
MKP_SHM_TYPE(Registry);
MKP_SHM_TYPE(ChannelWake);
MKP_SHM_TYPE(ChannelAnswer);
MKP_SHM_TYPE(CommandResult);
MKP_SHM_TYPE(ObstacleRecord);
MKP_SHM_TYPE(StaticScene);
MKP_SHM_TYPE(DoubleBuffered<DynamicState>);
MKP_SHM_TYPE(DoubleBuffered<Registry>);
MKP_SHM_TYPE(StateHeader);
MKP_SHM_TYPE(AttachRequest);
MKP_SHM_TYPE(Proposals);
MKP_SHM_TYPE(MailboxPost);
MKP_SHM_TYPE(Channel);
MKP_SHM_TYPE(Command);
MKP_SHM_TYPE(MboxHeader);
#undef MKP_SHM_TYPE

// Seqlock payloads are copied word by word with atomic_ref<uint64_t>.
static_assert(sizeof(DynamicState) % 8 == 0 && alignof(DynamicState) >= 8);
static_assert(sizeof(Registry) % 8 == 0 && alignof(Registry) >= 8);
static_assert(sizeof(MailboxPost) % 8 == 0 && alignof(MailboxPost) >= 8);
// Fixed sizes and alignments: a change to any of them is a layout change and must bump
// kLayoutVersion (the pins below name the version they were measured at, so the compiler stops
// whoever changes a type without deciding about the version).
#define MKP_SHM_PIN(T, size, align)                                                  \
  static_assert(kLayoutVersion == 9 && sizeof(T) == (size) && alignof(T) == (align), \
                #T ": size or alignment changed; bump kLayoutVersion and update this pin")
MKP_SHM_PIN(Contribution, 192, 8);
MKP_SHM_PIN(DynamicState, 1152, 8);
MKP_SHM_PIN(AgentEntry, 400, 8);
MKP_SHM_PIN(Registry, 6408, 8);
MKP_SHM_PIN(ChannelWake, 64, 64);
MKP_SHM_PIN(ChannelAnswer, 256, 64);
MKP_SHM_PIN(CommandResult, 256, 64);
MKP_SHM_PIN(ObstacleRecord, 184, 8);
MKP_SHM_PIN(StaticScene, 632, 8);
MKP_SHM_PIN(DoubleBuffered<DynamicState>, 2328, 8);
MKP_SHM_PIN(DoubleBuffered<Registry>, 12840, 8);
MKP_SHM_PIN(StateHeader, 34496, 64);
MKP_SHM_PIN(AttachRequest, 344, 8);
MKP_SHM_PIN(Proposals, 832, 8);
MKP_SHM_PIN(MailboxPost, 1048, 8);
MKP_SHM_PIN(Channel, 1472, 64);
MKP_SHM_PIN(Command, 368, 8);
MKP_SHM_PIN(MboxHeader, 59072, 64);
#undef MKP_SHM_PIN

}  // namespace mkp::bb
