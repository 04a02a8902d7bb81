#include "io/logs/rosbag2_sqlite.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

namespace gyrocal {

namespace {

namespace fs = std::filesystem;

struct CloseDb {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct Finalize {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Db = std::unique_ptr<sqlite3, CloseDb>;
using Statement = std::unique_ptr<sqlite3_stmt, Finalize>;

bool is_sqlite_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof head);
  return is_sqlite(std::string_view(head, static_cast<size_t>(in.gcount())));
}

// A split bag's files in the order of the number before ".db3" (bag_0.db3, bag_1.db3, …).
std::vector<std::string> db3_files(const fs::path& folder) {
  std::vector<std::pair<long, std::string>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".db3" || !is_sqlite_file(p)) continue;
    const std::string stem = p.stem().string();
    const size_t underscore = stem.rfind('_');
    long n = 0;
    if (underscore != std::string::npos)
      n = std::strtol(stem.c_str() + underscore + 1, nullptr, 10);
    found.emplace_back(n, p.string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& [n, p] : found) out.push_back(std::move(p));
  return out;
}

Result<Db> open_db(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK)
    return bad_input(fmt::format("{}: not readable as SQLite: {}", path,
                                 raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
  return db;
}

Result<Statement> prepare(sqlite3* db, const std::string& path, const char* sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK)
    return bad_input(fmt::format("{}: not a rosbag2 bag ({})", path, sqlite3_errmsg(db)));
  return Statement(raw);
}

std::string text(sqlite3_stmt* s, int column) {
  const unsigned char* t = sqlite3_column_text(s, column);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

bool is_sqlite(std::string_view head) {
  return head.substr(0, 16) == std::string_view("SQLite format 3\0", 16);
}

bool is_rosbag2_folder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && !db3_files(path).empty();
}

Result<Rosbag2Sqlite> Rosbag2Sqlite::open(const std::string& path) {
  Rosbag2Sqlite bag;
  std::error_code ec;
  bag.files_ = fs::is_directory(path, ec) ? db3_files(path) : std::vector<std::string>{path};
  if (bag.files_.empty()) return bad_input(path + ": no .db3 file in this folder");
  if (fs::is_directory(path, ec)) {
    std::ifstream meta(fs::path(path) / "metadata.yaml");
    std::string line;
    while (std::getline(meta, line))
      if (line.find("compression_format:") != std::string::npos &&
          line.find("\"\"") == std::string::npos && line.find("''") == std::string::npos &&
          line.find_first_not_of(" \t", line.find(':') + 1) != std::string::npos)
        return bad_input(path + ": a compressed rosbag2 bag (" + line.substr(line.find(':') + 1) +
                         "): decompress it first (ros2 bag decompress)");
  }
  std::map<std::string, size_t> index;  // topic name → topics_
  for (const std::string& file : bag.files_) {
    auto db = open_db(file);
    if (!db) return db.error();
    auto topics = prepare(db->get(), file,
                          "SELECT t.name, t.type, t.serialization_format, COUNT(m.id), "
                          "MIN(m.timestamp), MAX(m.timestamp) FROM topics t LEFT JOIN messages m "
                          "ON m.topic_id = t.id GROUP BY t.id ORDER BY t.id");
    if (!topics) return topics.error();
    int rc = SQLITE_ROW;
    while ((rc = sqlite3_step(topics->get())) == SQLITE_ROW) {
      sqlite3_stmt* s = topics->get();
      const std::string name = text(s, 0);
      auto [it, added] = index.try_emplace(name, bag.topics_.size());
      if (added) bag.topics_.push_back({name, text(s, 1), text(s, 2), 0, 0, 0});
      Rosbag2Topic& t = bag.topics_[it->second];
      const auto count = static_cast<size_t>(sqlite3_column_int64(s, 3));
      if (count > 0) {
        const auto first = static_cast<uint64_t>(sqlite3_column_int64(s, 4));
        const auto last = static_cast<uint64_t>(sqlite3_column_int64(s, 5));
        t.first_ns = t.count == 0 ? first : std::min(t.first_ns, first);
        t.last_ns = std::max(t.last_ns, last);
      }
      t.count += count;
    }
    if (rc != SQLITE_DONE)
      return bad_input(
          fmt::format("{}: its topics do not read ({})", file, sqlite3_errmsg(db->get())));
  }
  return bag;
}

Status Rosbag2Sqlite::for_each(
    const std::string& topic,
    const std::function<void(uint64_t time_ns, std::string_view data)>& visit) const {
  for (const std::string& file : files_) {
    auto db = open_db(file);
    if (!db) return db.error();
    auto messages = prepare(db->get(), file,
                            "SELECT m.timestamp, m.data FROM messages m JOIN topics t ON "
                            "m.topic_id = t.id WHERE t.name = ?1 ORDER BY m.timestamp, m.id");
    if (!messages) return messages.error();
    sqlite3_bind_text(messages->get(), 1, topic.c_str(), -1, SQLITE_TRANSIENT);
    int rc = SQLITE_ROW;
    while ((rc = sqlite3_step(messages->get())) == SQLITE_ROW) {
      sqlite3_stmt* s = messages->get();
      const auto* data = static_cast<const char*>(sqlite3_column_blob(s, 1));
      const auto size = static_cast<size_t>(sqlite3_column_bytes(s, 1));
      visit(static_cast<uint64_t>(sqlite3_column_int64(s, 0)),
            std::string_view(data ? data : "", data ? size : 0));
    }
    if (rc != SQLITE_DONE)
      return bad_input(
          fmt::format("{}: its messages do not read ({})", file, sqlite3_errmsg(db->get())));
  }
  return ok_status();
}

}  // namespace gyrocal
