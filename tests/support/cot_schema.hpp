#pragma once
// Test support: CoT event XML checked against tests/data/cot/event.xsd with libxml2
// (xmlSchemaValidateDoc), and the attributes of its elements, for the cot unit and integration
// tests. Link with LibXml2::LibXml2.

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlschemas.h>

namespace ldst::testing {

/// The attributes of <event>, <point>, <detail>/<contact> and <detail>/<ldst>.
struct ParsedCotEvent {
  std::map<std::string, std::string> event, point, contact, ldst;
};

class CotSchema {
 public:
  /// Loads the schema from $LDST_SOURCE_DIR/tests/data/cot/event.xsd; error() says why not.
  CotSchema() {
    const char* source = std::getenv("LDST_SOURCE_DIR");
    const std::string path =
        std::string(source != nullptr ? source : ".") + "/tests/data/cot/event.xsd";
    xmlSchemaParserCtxtPtr parser = xmlSchemaNewParserCtxt(path.c_str());
    if (parser != nullptr) schema_ = xmlSchemaParse(parser);
    xmlSchemaFreeParserCtxt(parser);
    if (schema_ == nullptr) error_ = "cannot load " + path;
  }
  ~CotSchema() {
    if (schema_ != nullptr) xmlSchemaFree(schema_);
  }
  CotSchema(const CotSchema&) = delete;
  CotSchema& operator=(const CotSchema&) = delete;
  const std::string& error() const { return error_; }

  /// "" when `xml` is one well-formed event valid against the schema; otherwise libxml2's
  /// messages. On success `parsed` (if given) holds its attributes.
  std::string Validate(const std::string& xml, ParsedCotEvent* parsed = nullptr) const {
    if (schema_ == nullptr) return error_;
    std::string messages;
    xmlDocPtr doc = xmlReadMemory(xml.data(), static_cast<int>(xml.size()), "event.xml", nullptr,
                                  XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (doc == nullptr) return "not well-formed XML";
    xmlSchemaValidCtxtPtr context = xmlSchemaNewValidCtxt(schema_);
    xmlSchemaSetValidErrors(context, &CotSchema::Collect, &CotSchema::Collect, &messages);
    const int rc = xmlSchemaValidateDoc(context, doc);
    xmlSchemaFreeValidCtxt(context);
    if (rc != 0 && messages.empty())
      messages = "invalid (xmlSchemaValidateDoc " + std::to_string(rc) + ")";
    if (rc == 0 && parsed != nullptr) Extract(xmlDocGetRootElement(doc), parsed);
    xmlFreeDoc(doc);
    return messages;
  }

 private:
  static void Collect(void* context, const char* format, ...) {
    char buffer[1024];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    *static_cast<std::string*>(context) += buffer;
  }
  static std::map<std::string, std::string> Attributes(xmlNodePtr node) {
    std::map<std::string, std::string> out;
    for (xmlAttrPtr a = node->properties; a != nullptr; a = a->next) {
      xmlChar* value = xmlNodeGetContent(reinterpret_cast<xmlNodePtr>(a));
      out[reinterpret_cast<const char*>(a->name)] =
          value != nullptr ? reinterpret_cast<const char*>(value) : "";
      xmlFree(value);
    }
    return out;
  }
  static void Extract(xmlNodePtr root, ParsedCotEvent* parsed) {
    parsed->event = Attributes(root);
    for (xmlNodePtr child = root->children; child != nullptr; child = child->next) {
      if (child->type != XML_ELEMENT_NODE) continue;
      const std::string name = reinterpret_cast<const char*>(child->name);
      if (name == "point") parsed->point = Attributes(child);
      if (name != "detail") continue;
      for (xmlNodePtr d = child->children; d != nullptr; d = d->next) {
        if (d->type != XML_ELEMENT_NODE) continue;
        const std::string detail = reinterpret_cast<const char*>(d->name);
        if (detail == "contact") parsed->contact = Attributes(d);
        if (detail == "ldst") parsed->ldst = Attributes(d);
      }
    }
  }
  xmlSchemaPtr schema_ = nullptr;
  std::string error_;
};

}  // namespace ldst::testing
