// The ranks over MPI (Open MPI): built when CELLMAP_MPI is on.
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "pipeline/core/error.hpp"
#include "pipeline/mpi/ranks.hpp"

namespace cellmap::ranks {

namespace {
bool g_active = false;
int g_rank = 0;
int g_size = 1;
constexpr int kTag = 16;
constexpr std::size_t kChunk = std::size_t{64} << 20;

/// MPI's words for an error code.
std::string words(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  if (MPI_Error_string(code, text, &length) != MPI_SUCCESS) return "error " + std::to_string(code);
  return std::string(text, static_cast<std::size_t>(length));
}

void check(int code, const std::string& what) {
  if (code != MPI_SUCCESS) throw Error(name(g_rank) + ": " + what + ": " + words(code));
}
}  // namespace

bool available() { return true; }

Session::Session() {
  if (!launchedAsRanks()) return;
  int provided = 0;
  // Only the main thread calls MPI; the others insert.
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw Error("mpirun started cellmap as one of several ranks, but MPI could not start");
  // Errors come back as codes (thrown as cellmap::Error naming the rank) instead of ending the
  // process from inside MPI, so that the message says what failed.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_active = true;
}

Session::~Session() {
  if (!g_active) return;
  MPI_Finalize();
  g_active = false;
}

int rank() { return g_rank; }
int size() { return g_size; }

void send(int to, std::string_view bytes) {
  const auto total = static_cast<std::uint64_t>(bytes.size());
  const std::string what = "cannot send to " + name(to);
  check(MPI_Send(&total, 1, MPI_UINT64_T, to, kTag, MPI_COMM_WORLD), what);
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const std::size_t n = std::min(kChunk, bytes.size() - at);
    check(MPI_Send(bytes.data() + at, static_cast<int>(n), MPI_BYTE, to, kTag, MPI_COMM_WORLD),
          what);
  }
}

std::string receive(int from) {
  const std::string what = "cannot receive from " + name(from);
  std::uint64_t total = 0;
  check(MPI_Recv(&total, 1, MPI_UINT64_T, from, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), what);
  std::string bytes(static_cast<std::size_t>(total), '\0');
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const std::size_t n = std::min(kChunk, bytes.size() - at);
    check(MPI_Recv(bytes.data() + at, static_cast<int>(n), MPI_BYTE, from, kTag, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          what);
  }
  return bytes;
}

void barrier() {
  if (g_active) check(MPI_Barrier(MPI_COMM_WORLD), "cannot wait for the other ranks");
}

void abortAll(int exit_code) {
  if (g_active) MPI_Abort(MPI_COMM_WORLD, exit_code);
}

}  // namespace cellmap::ranks
