#pragma once
// A tiny XML well-formedness checker for the plot tests (no libxml2 needed).
//
// Accepts: an optional <?xml ...?> declaration, comments, one root element, nested elements with
// attributes quoted in ' or ", character data. Rejects: unbalanced or mismatched tags,
// unquoted or duplicate attributes, a raw '<' in text or attribute values, an '&' that does not
// start &amp; &lt; &gt; &quot; &apos; or a numeric reference, anything after the root but
// whitespace. On success the elements are returned flat, in document order, with attribute
// values and direct text unescaped.

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ldst::plot::testing {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  ///< direct character data, unescaped, concatenated
  int depth = 0;     ///< 0 for the root
};

struct XmlDocument {
  std::vector<XmlElement> elements;
  std::string error;  ///< empty when well formed
  bool ok() const { return error.empty(); }
};

XmlDocument ParseXml(std::string_view text);

/// Direct texts of all <text> elements, in document order.
std::vector<std::string> TextContents(const XmlDocument& doc);

}  // namespace ldst::plot::testing
