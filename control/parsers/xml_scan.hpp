#pragma once
// A scan of XML text as TinyXML (urdfdom's parser) and assimp's COLLADA reader split it into
// tags, without building a tree: used to check inputs before a recursive parser sees them
// (element nesting depth, joint loops in a URDF). Header only, no dependencies: the URDF
// loader (engine/) and the mesh loader (engine/render/) both use it.

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <string_view>

namespace fbsim::parsers {

// One tag of an XML text, as TinyXML (urdfdom's parser) splits the text into nodes:
// "<!--" to "-->", "<![CDATA[" to "]]>", any other "<!" or "<?" to the next '>' (no tag),
// "</name>" an end tag, "<name ...>" a start tag, "<name .../>" an empty element; quoted
// attribute values may hold '>' and '<'.
struct XmlTag {
  int depth = 0;                 ///< 1 for the top-level element
  std::string_view name;
  std::string_view attributes;   ///< the text between the name and '>' (start tags)
  bool end = false;              ///< "</name>"
  bool empty = false;            ///< "<name/>"
};

// Calls on_tag(const XmlTag&) for every tag in order; stops when it returns false.
template <class F>
void scanXml(std::string_view text, F&& on_tag) {
  int depth = 0;
  const std::size_t n = text.size();
  auto skipPast = [&](std::size_t from, std::string_view end) {
    const auto at = text.find(end, from);
    return at == std::string_view::npos ? n : at + end.size();
  };
  auto nameEnd = [&](std::size_t from) {
    while (from < n && !std::isspace(static_cast<unsigned char>(text[from])) && text[from] != '/' && text[from] != '>') ++from;
    return from;
  };
  std::size_t i = 0;
  while (i < n) {
    if (text[i] != '<') {
      ++i;
      continue;
    }
    const std::string_view rest = text.substr(i);
    if (rest.substr(0, 4) == "<!--") {
      i = skipPast(i + 4, "-->");
    } else if (rest.substr(0, 9) == "<![CDATA[") {
      i = skipPast(i + 9, "]]>");
    } else if (rest.substr(0, 2) == "<!" || rest.substr(0, 2) == "<?") {
      i = skipPast(i + 2, ">");
    } else if (rest.substr(0, 2) == "</") {
      XmlTag tag;
      tag.depth = depth;
      tag.name = text.substr(i + 2, nameEnd(i + 2) - (i + 2));
      tag.end = true;
      if (depth > 0) --depth;
      if (!on_tag(tag)) return;
      i = skipPast(i + 2, ">");
    } else {
      // A start tag: to its '>' outside quotes.
      const std::size_t name_end = nameEnd(i + 1);
      std::size_t k = name_end;
      char quote = 0;
      bool closed = false;
      for (; k < n; ++k) {
        const char c = text[k];
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          closed = true;
          break;
        }
      }
      XmlTag tag;
      tag.depth = depth + 1;
      tag.name = text.substr(i + 1, name_end - (i + 1));
      tag.empty = closed && text[k - 1] == '/';
      tag.attributes = text.substr(name_end, (closed ? k : n) - name_end);
      if (!tag.empty) ++depth;
      if (!on_tag(tag)) return;
      i = closed ? k + 1 : n;
    }
  }
}

/// Deepest element nesting in an XML text as TinyXML would parse it (comments, CDATA,
/// declarations and quoted attribute values skipped), counting stops once above `limit`.
[[nodiscard]] inline int xmlNestingDepth(std::string_view text, int limit) {
  int deepest = 0;
  scanXml(text, [&](const XmlTag& tag) {
    if (!tag.end) deepest = std::max(deepest, tag.depth);
    return deepest <= limit;
  });
  return deepest;
}

}  // namespace fbsim::parsers
