#pragma once
// One CSV writer for every history file: a header row, then one row per accepted step, flushed as written
// so that a run that dies keeps every row it accepted. A restarted run (docs/restart.md) resumes the file at the
// length its checkpoint saved, so that the rows after it are written again, byte for byte.

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace pfsi {

class CsvWriter {
 public:
  CsvWriter() = default;
  /// When open() creates the file: Now (with its header), or Later (at start(), the first row() or resume(): a
  /// process that may be restored does not truncate the history it will resume).
  enum class Start { Now, Later };
  /// open(path, columns): the file holds the header at once.
  CsvWriter(const std::string& path, std::vector<std::string> columns);
  /// Name the file and its columns, and create it now or later.
  void open(const std::string& path, std::vector<std::string> columns, Start when = Start::Now);
  /// Create the file (truncating) with its header, unless it is already started or resumed.
  void start();
  bool isOpen() const { return m_out.is_open(); }
  /// Write one row (start() first if needed); throws InputError if the size differs from the header.
  void row(const std::vector<double>& values);
  /// Bytes written so far (header included), what a checkpoint saves.
  std::uint64_t bytes();
  /// Continue the existing file after its first `bytes` bytes (truncating the rest): a restart. Throws InputError
  /// naming the file when it is missing or shorter, or when its header is not this writer's.
  void resume(std::uint64_t bytes);
  const std::vector<std::string>& columns() const { return m_columns; }

 private:
  std::string m_path;
  std::vector<std::string> m_columns;
  std::ofstream m_out;
};

}  // namespace pfsi
