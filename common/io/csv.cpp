#include "io/csv.hpp"

#include <cmath>
#include <utility>

#include "io/file_io.hpp"
#include "io/number_text.hpp"

namespace ldst::io {
namespace {

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
constexpr size_t kMaxQuotedTextInMessages = 40;

std::string_view TrimBlanks(std::string_view text) {
  const size_t first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const size_t last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

/// `"text"` for error messages: control characters shown as '?', long text shortened.
std::string QuoteForMessage(std::string_view text) {
  std::string quoted = "\"";
  for (size_t i = 0; i < text.size() && i < kMaxQuotedTextInMessages; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    quoted += c < 0x20 || c == 0x7F ? '?' : text[i];
  }
  if (text.size() > kMaxQuotedTextInMessages) quoted += "...";
  quoted += '"';
  return quoted;
}

/// One record as found in the text, before it is checked against the header.
struct RawRecord {
  size_t line = 0;
  std::vector<std::string> fields;
  std::string problem;
};

/// Splits CSV text into records, tracking 1-based line numbers.
class RecordSplitter {
 public:
  explicit RecordSplitter(std::string_view text) : text_(text) {
    if (text_.substr(0, kUtf8Bom.size()) == kUtf8Bom) pos_ = kUtf8Bom.size();
  }

  /// The next record; nullopt at the end of the text; an error for an unterminated quote.
  Result<std::optional<RawRecord>> Next() {
    while (!AtEnd() && AtLineEnd()) ConsumeLineEnd();  // blank lines
    if (AtEnd()) return std::optional<RawRecord>();
    RawRecord record;
    record.line = line_;
    while (true) {
      std::string field;
      // A ',' that ends the text leaves pos_ at the end: the last field is empty.
      if (!AtEnd() && text_[pos_] == '"') {
        const size_t quote_line = line_;
        if (!ReadQuoted(&field)) {
          return InvalidArgument("line " + std::to_string(quote_line) +
                                 ": unterminated quoted field");
        }
        if (!AtEnd() && text_[pos_] != ',' && !AtLineEnd()) {
          NoteProblem(&record, "text after the closing quote of field " +
                                   std::to_string(record.fields.size() + 1));
          record.fields.push_back(std::move(field));
          SkipRestOfLine();
          return std::optional<RawRecord>(std::move(record));
        }
      } else {
        field = ReadUnquoted();
        if (field.find('"') != std::string::npos) {
          NoteProblem(&record,
                      "a quote inside unquoted field " + std::to_string(record.fields.size() + 1));
        }
      }
      record.fields.push_back(std::move(field));
      if (!AtEnd() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (!AtEnd()) ConsumeLineEnd();
      return std::optional<RawRecord>(std::move(record));
    }
  }

 private:
  bool AtEnd() const { return pos_ >= text_.size(); }
  /// "\n", "\r\n", or a "\r" that ends the text.
  bool AtLineEnd() const {
    if (text_[pos_] == '\n') return true;
    return text_[pos_] == '\r' && (pos_ + 1 == text_.size() || text_[pos_ + 1] == '\n');
  }
  void ConsumeLineEnd() {
    if (text_[pos_] == '\r') ++pos_;
    if (!AtEnd() && text_[pos_] == '\n') ++pos_;
    ++line_;
  }
  void SkipRestOfLine() {
    while (!AtEnd() && !AtLineEnd()) ++pos_;
    if (!AtEnd()) ConsumeLineEnd();
  }
  static void NoteProblem(RawRecord* record, std::string problem) {
    if (record->problem.empty()) record->problem = std::move(problem);
  }

  /// Reads a quoted field starting at the opening quote; false when the text ends inside it.
  bool ReadQuoted(std::string* field) {
    ++pos_;  // opening quote
    while (!AtEnd()) {
      const char c = text_[pos_];
      if (c == '"') {
        if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '"') {
          *field += '"';
          pos_ += 2;
          continue;
        }
        ++pos_;  // closing quote
        return true;
      }
      if (c == '\n') ++line_;
      *field += c;
      ++pos_;
    }
    return false;
  }

  std::string ReadUnquoted() {
    const size_t start = pos_;
    while (!AtEnd() && text_[pos_] != ',' && !AtLineEnd()) ++pos_;
    return std::string(text_.substr(start, pos_ - start));
  }

  std::string_view text_;
  size_t pos_ = 0;
  size_t line_ = 1;
};

}  // namespace

// ---- CsvHeader ---------------------------------------------------------------------------------

Result<CsvHeader> CsvHeader::FromNames(std::vector<std::string> names) {
  CsvHeader header;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) {
      return InvalidArgument("header column " + std::to_string(i + 1) + " has no name");
    }
    const auto [it, inserted] = header.index_.emplace(names[i], i);
    if (!inserted) {
      return InvalidArgument("duplicate column name " + QuoteForMessage(names[i]) +
                             " in the header (columns " + std::to_string(it->second + 1) + " and " +
                             std::to_string(i + 1) + ")");
    }
  }
  header.names_ = std::move(names);
  return header;
}

std::optional<size_t> CsvHeader::IndexOf(std::string_view name) const {
  const auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

// ---- CsvRecord ---------------------------------------------------------------------------------

CsvRecord::CsvRecord(std::shared_ptr<const CsvHeader> header, size_t line,
                     std::vector<std::string> fields, std::string problem)
    : header_(std::move(header)),
      line_(line),
      fields_(std::move(fields)),
      problem_(std::move(problem)) {}

Status CsvRecord::status() const {
  if (problem_.empty()) return Status::Ok();
  return InvalidArgument("line " + std::to_string(line_) + ": " + problem_);
}

bool CsvRecord::HasColumn(std::string_view column) const {
  return header_->IndexOf(column).has_value();
}

Status CsvRecord::FieldError(std::string_view column, std::string_view reason) const {
  return InvalidArgument("line " + std::to_string(line_) + ", column " + std::string(column) +
                         ": " + std::string(reason));
}

Result<const std::string*> CsvRecord::Field(std::string_view column) const {
  const std::optional<size_t> index = header_->IndexOf(column);
  if (!index) return FieldError(column, "no such column in the header");
  if (*index >= fields_.size()) {
    return FieldError(
        column, "missing field (the record has " + std::to_string(fields_.size()) + " field(s))");
  }
  return &fields_[*index];
}

Result<std::string> CsvRecord::GetString(std::string_view column) const {
  Result<const std::string*> field = Field(column);
  if (!field.ok()) return field.status();
  return **field;
}

Result<std::optional<std::string>> CsvRecord::GetOptionalString(std::string_view column) const {
  if (!HasColumn(column)) return std::optional<std::string>();
  Result<const std::string*> field = Field(column);
  if (!field.ok()) return field.status();
  if ((*field)->empty()) return std::optional<std::string>();
  return std::optional<std::string>(**field);
}

Result<double> CsvRecord::GetDouble(std::string_view column, NonFinite non_finite) const {
  Result<const std::string*> field = Field(column);
  if (!field.ok()) return field.status();
  const std::string_view text = TrimBlanks(**field);
  if (text.empty()) return FieldError(column, "empty field, expected a number");
  const ParsedNumber parsed = ParseDecimal(text);
  if (!parsed.value) {
    const char* reason =
        parsed.error == NumberError::kOutOfRange ? " is out of range" : " is not a number";
    return FieldError(column, QuoteForMessage(**field) + reason);
  }
  if (non_finite == NonFinite::kReject && !std::isfinite(*parsed.value)) {
    return FieldError(column, QuoteForMessage(**field) + " is not a finite number");
  }
  return *parsed.value;
}

Result<std::optional<double>> CsvRecord::GetOptionalDouble(std::string_view column,
                                                           NonFinite non_finite) const {
  if (!HasColumn(column)) return std::optional<double>();
  Result<const std::string*> field = Field(column);
  if (!field.ok()) return field.status();
  if (TrimBlanks(**field).empty()) return std::optional<double>();
  Result<double> value = GetDouble(column, non_finite);
  if (!value.ok()) return value.status();
  return std::optional<double>(*value);
}

// ---- CsvReader ---------------------------------------------------------------------------------

CsvReader::CsvReader(std::string source, std::shared_ptr<const CsvHeader> header,
                     std::vector<CsvRecord> rows)
    : source_(std::move(source)), header_(std::move(header)), rows_(std::move(rows)) {}

Result<CsvReader> CsvReader::ReadFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return Parse(*text, path);
}

Result<CsvReader> CsvReader::Parse(std::string_view text, std::string source) {
  const auto fail = [&source](const Status& status) {
    return Status(status.code(), source + ": " + status.message());
  };
  RecordSplitter splitter(text);
  Result<std::optional<RawRecord>> first = splitter.Next();
  if (!first.ok()) return fail(first.status());
  if (!first->has_value()) return fail(InvalidArgument("empty file, expected a header line"));
  RawRecord& header_record = **first;
  if (!header_record.problem.empty()) {
    return fail(InvalidArgument("line " + std::to_string(header_record.line) +
                                ": bad header: " + header_record.problem));
  }
  for (std::string& name : header_record.fields) name = std::string(TrimBlanks(name));
  Result<CsvHeader> header = CsvHeader::FromNames(std::move(header_record.fields));
  if (!header.ok()) {
    return fail(InvalidArgument("line " + std::to_string(header_record.line) + ": " +
                                header.status().message()));
  }
  auto shared_header = std::make_shared<const CsvHeader>(std::move(header).value());
  const size_t column_count = shared_header->names().size();

  std::vector<CsvRecord> rows;
  while (true) {
    Result<std::optional<RawRecord>> next = splitter.Next();
    if (!next.ok()) return fail(next.status());
    if (!next->has_value()) break;
    RawRecord& raw = **next;
    if (raw.problem.empty() && raw.fields.size() != column_count) {
      raw.problem = std::to_string(raw.fields.size()) + " field(s), but the header has " +
                    std::to_string(column_count) + " columns";
    }
    rows.emplace_back(shared_header, raw.line, std::move(raw.fields), std::move(raw.problem));
  }
  return CsvReader(std::move(source), std::move(shared_header), std::move(rows));
}

Status CsvReader::RequireColumns(std::initializer_list<std::string_view> names) const {
  std::string missing;
  for (const std::string_view name : names) {
    if (HasColumn(name)) continue;
    if (!missing.empty()) missing += ", ";
    missing += name;
  }
  if (missing.empty()) return Status::Ok();
  return InvalidArgument(source_ + ": missing required column(s): " + missing);
}

// ---- CsvWriter ---------------------------------------------------------------------------------

CsvWriter::CsvWriter(const std::vector<std::string>& columns) : column_count_(columns.size()) {
  for (const std::string& name : columns) Add(std::string_view{name});
  text_ = std::move(row_);
  text_ += '\n';
  row_.clear();
  row_fields_ = 0;
}

void CsvWriter::AppendField(std::string_view text, bool may_need_quotes) {
  if (row_fields_ > 0) row_ += ',';
  ++row_fields_;
  const bool needs_quotes =
      may_need_quotes && (text.find_first_of(",\"\r\n") != std::string_view::npos ||
                          (text.empty() && column_count_ == 1));  // keep the line non-blank
  if (!needs_quotes) {
    row_ += text;
    return;
  }
  row_ += '"';
  for (const char c : text) {
    if (c == '"') row_ += '"';
    row_ += c;
  }
  row_ += '"';
}

CsvWriter& CsvWriter::Add(std::string_view text) {
  AppendField(text, /*may_need_quotes=*/true);
  return *this;
}

CsvWriter& CsvWriter::Add(double value) {
  AppendField(FormatShortest(value), /*may_need_quotes=*/false);
  return *this;
}

CsvWriter& CsvWriter::AddFixed(double value, int decimals) {
  AppendField(FormatFixed(value, decimals), /*may_need_quotes=*/false);
  return *this;
}

Status CsvWriter::EndRow() {
  const size_t fields = row_fields_;
  std::string row = std::move(row_);
  row_.clear();
  row_fields_ = 0;
  if (fields != column_count_) {
    return InvalidArgument("CSV row with " + std::to_string(fields) + " fields, but " +
                           std::to_string(column_count_) + " columns");
  }
  text_ += row;
  text_ += '\n';
  return Status::Ok();
}

Status CsvWriter::WriteFile(const std::string& path) const {
  return WriteTextFileAtomic(path, text_);
}

}  // namespace ldst::io
