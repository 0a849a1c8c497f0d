#include "common/Csv.hpp"

#include <cstdio>
#include <filesystem>

#include "common/Error.hpp"

namespace pfsi {

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns) { open(path, std::move(columns)); }

void CsvWriter::open(const std::string& path, std::vector<std::string> columns, Start when) {
  if (m_out.is_open()) m_out.close();
  m_path = path;
  m_columns = std::move(columns);
  if (when == Start::Now) start();
}

namespace {

std::string headerLine(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) line += (i ? "," : "") + columns[i];
  return line + "\n";
}

}  // namespace

std::uint64_t CsvWriter::bytes() {
  start();
  m_out.flush();
  std::error_code error;
  const auto size = std::filesystem::file_size(m_path, error);
  if (error) throw InputError(m_path, "cannot measure the history file: " + error.message());
  return static_cast<std::uint64_t>(size);
}

void CsvWriter::resume(std::uint64_t bytes) {
  if (m_out.is_open()) m_out.close();
  std::error_code error;
  const auto size = std::filesystem::file_size(m_path, error);
  if (error) throw InputError(m_path, "cannot resume the history file: " + error.message());
  if (size < bytes)
    throw InputError(m_path, "the history file has " + std::to_string(size) + " bytes, its checkpoint " +
                                 std::to_string(bytes) + ": it is not the file the checkpoint was written with");
  {
    std::ifstream in(m_path);
    std::string first;
    std::getline(in, first);
    if (first + "\n" != headerLine(m_columns))
      throw InputError(m_path, "the history file's header is not this run's columns: cannot resume it");
  }
  std::filesystem::resize_file(m_path, bytes, error);
  if (error) throw InputError(m_path, "cannot truncate the history file: " + error.message());
  m_out.open(m_path, std::ios::app);
  if (!m_out) throw InputError(m_path, "cannot write the file");
}

void CsvWriter::start() {
  if (m_out.is_open()) return;
  m_out.open(m_path, std::ios::trunc);
  if (!m_out) throw InputError(m_path, "cannot write the file");
  m_out << headerLine(m_columns);
  m_out.flush();
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != m_columns.size())
    throw InputError(m_path, "row of " + std::to_string(values.size()) + " values, header has " +
                                 std::to_string(m_columns.size()) + " columns");
  start();
  char buf[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%.10g", values[i]);
    m_out << (i ? "," : "") << buf;
  }
  m_out << '\n';
  m_out.flush();
}

}  // namespace pfsi
