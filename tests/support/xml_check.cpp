#include "xml_check.hpp"

#include <cctype>

namespace ldst::plot::testing {
namespace {

bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_' || c == ':' ||
         c == '.' || static_cast<unsigned char>(c) >= 0x80;
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  XmlDocument Run() {
    SkipDeclaration();
    SkipMisc();
    if (!AtEnd() && Peek() == '<') {
      ParseElement(0);
    } else {
      Fail("no root element");
    }
    if (doc_.ok()) SkipMisc();
    if (doc_.ok() && !AtEnd()) Fail("content after the root element");
    return std::move(doc_);
  }

 private:
  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek() const { return text_[pos_]; }
  bool StartsWith(std::string_view s) const { return text_.substr(pos_, s.size()) == s; }
  void Fail(const std::string& what) {
    if (doc_.ok()) doc_.error = what + " at offset " + std::to_string(pos_);
  }
  void SkipSpace() {
    while (!AtEnd() && std::isspace(static_cast<unsigned char>(Peek())) != 0) ++pos_;
  }

  void SkipDeclaration() {
    if (!StartsWith("<?xml")) return;
    const std::size_t end = text_.find("?>", pos_);
    if (end == std::string_view::npos) return Fail("unterminated declaration");
    pos_ = end + 2;
  }

  // Whitespace and comments.
  void SkipMisc() {
    for (;;) {
      SkipSpace();
      if (!StartsWith("<!--")) return;
      const std::size_t end = text_.find("-->", pos_ + 4);
      if (end == std::string_view::npos) return Fail("unterminated comment");
      pos_ = end + 3;
    }
  }

  std::string ParseName() {
    const std::size_t start = pos_;
    while (!AtEnd() && IsNameChar(Peek())) ++pos_;
    if (pos_ == start) Fail("expected a name");
    return std::string(text_.substr(start, pos_ - start));
  }

  // Unescapes character data up to (not including) a char in `stop`; fails on raw '<'.
  std::string ParseCharData(std::string_view stop) {
    std::string out;
    while (!AtEnd() && stop.find(Peek()) == std::string_view::npos) {
      const char c = Peek();
      if (c == '<') {
        Fail("raw '<' in character data");
        return out;
      }
      if (c == '&') {
        if (!ParseEntity(out)) return out;
        continue;
      }
      out += c;
      ++pos_;
    }
    return out;
  }

  bool ParseEntity(std::string& out) {
    const std::size_t end = text_.find(';', pos_);
    if (end == std::string_view::npos || end - pos_ > 10) {
      Fail("bare '&'");
      return false;
    }
    const std::string_view name = text_.substr(pos_ + 1, end - pos_ - 1);
    if (name == "amp")
      out += '&';
    else if (name == "lt")
      out += '<';
    else if (name == "gt")
      out += '>';
    else if (name == "quot")
      out += '"';
    else if (name == "apos")
      out += '\'';
    else if (name.size() > 1 && name[0] == '#') {
      const bool hex = name[1] == 'x';
      const std::string digits(name.substr(hex ? 2 : 1));
      if (digits.empty() || digits.find_first_not_of(hex ? "0123456789abcdefABCDEF"
                                                         : "0123456789") != std::string::npos) {
        Fail("bad numeric reference");
        return false;
      }
      const unsigned long code = std::stoul(digits, nullptr, hex ? 16 : 10);
      if (code < 0x80)
        out += static_cast<char>(code);
      else
        out += '?';  // not needed by the tests
    } else {
      Fail("unknown entity &" + std::string(name) + ";");
      return false;
    }
    pos_ = end + 1;
    return true;
  }

  void ParseAttributes(XmlElement& element) {
    for (;;) {
      const std::size_t before = pos_;
      SkipSpace();
      if (AtEnd()) return Fail("unterminated tag");
      if (Peek() == '>' || Peek() == '/') return;
      if (pos_ == before) return Fail("attributes must be separated by whitespace");
      const std::string name = ParseName();
      if (!doc_.ok()) return;
      SkipSpace();
      if (AtEnd() || Peek() != '=') return Fail("attribute " + name + " has no value");
      ++pos_;
      SkipSpace();
      if (AtEnd() || (Peek() != '"' && Peek() != '\'')) {
        return Fail("attribute " + name + " is not quoted");
      }
      const char quote = Peek();
      ++pos_;
      std::string value = ParseCharData(std::string_view(&quote, 1));
      if (!doc_.ok()) return;
      if (AtEnd()) return Fail("unterminated attribute value");
      ++pos_;  // closing quote
      if (!element.attributes.emplace(name, std::move(value)).second) {
        return Fail("duplicate attribute " + name);
      }
    }
  }

  void ParseElement(int depth) {
    ++pos_;  // '<'
    const std::size_t index = doc_.elements.size();
    doc_.elements.push_back({});
    doc_.elements[index].depth = depth;
    doc_.elements[index].name = ParseName();
    if (!doc_.ok()) return;
    ParseAttributes(doc_.elements[index]);
    if (!doc_.ok()) return;
    if (StartsWith("/>")) {
      pos_ += 2;
      return;
    }
    ++pos_;  // '>'
    ParseContent(index, depth);
  }

  void ParseContent(std::size_t index, int depth) {
    for (;;) {
      doc_.elements[index].text += ParseCharData("<");
      if (!doc_.ok()) return;
      if (AtEnd()) return Fail("unclosed <" + doc_.elements[index].name + ">");
      if (StartsWith("<!--")) {
        SkipMisc();
        if (!doc_.ok()) return;
      } else if (StartsWith("</")) {
        pos_ += 2;
        const std::string name = ParseName();
        SkipSpace();
        if (name != doc_.elements[index].name) {
          return Fail("</" + name + "> closes <" + doc_.elements[index].name + ">");
        }
        if (AtEnd() || Peek() != '>') return Fail("unterminated end tag");
        ++pos_;
        return;
      } else {
        ParseElement(depth + 1);
        if (!doc_.ok()) return;
      }
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  XmlDocument doc_;
};

}  // namespace

XmlDocument ParseXml(std::string_view text) { return Parser(text).Run(); }

std::vector<std::string> TextContents(const XmlDocument& doc) {
  std::vector<std::string> texts;
  for (const XmlElement& e : doc.elements) {
    if (e.name == "text") texts.push_back(e.text);
  }
  return texts;
}

}  // namespace ldst::plot::testing
