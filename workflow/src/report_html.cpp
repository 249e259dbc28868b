#include "granflow/workflow/report_html.hpp"

#include <md4c-html.h>

#include "granflow/geometry/error.hpp"

namespace granflow::workflow {

std::string markdown_text(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\\' || c == '`' || c == '*' || c == '[' || c == ']' || c == '<' || c == '|')
      out += '\\';
    out += c;
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* const digits =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < bytes.size(); k += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[k]) << 16 |
                       static_cast<unsigned char>(bytes[k + 1]) << 8 |
                       static_cast<unsigned char>(bytes[k + 2]);
    out += {digits[v >> 18], digits[v >> 12 & 63], digits[v >> 6 & 63], digits[v & 63]};
  }
  if (k + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[k]) << 16;
    out += {digits[v >> 18], digits[v >> 12 & 63], '=', '='};
  } else if (k + 2 == bytes.size()) {
    const unsigned v =
        static_cast<unsigned char>(bytes[k]) << 16 | static_cast<unsigned char>(bytes[k + 1]) << 8;
    out += {digits[v >> 18], digits[v >> 12 & 63], digits[v >> 6 & 63], '='};
  }
  return out;
}

std::string embed_figures(const std::string& html, const std::string& dir, const FileSystem& fs) {
  const std::string open = "<img src=\"figures/";
  std::string out;
  std::size_t from = 0;
  for (std::size_t at = html.find(open); at != std::string::npos; at = html.find(open, from)) {
    const std::size_t end = html.find('"', at + open.size());
    if (end == std::string::npos) break;
    const std::string name = html.substr(at + open.size(), end - at - open.size());
    out += html.substr(from, at - from);
    from = end + 1;
    const std::string file = dir + "/figures/" + name;
    const bool is_svg = name.size() > 4 && name.compare(name.size() - 4, 4, ".svg") == 0;
    const bool is_png = name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0;
    // An SVG is embedded as the PNG beside it when there is one; a PNG as itself.
    const std::string png = is_svg ? file.substr(0, file.size() - 4) + ".png" : file;
    if ((is_svg || is_png) && fs.exists(png))
      out += "<img src=\"data:image/png;base64," + base64(fs.read(png)) + "\"";
    else if (is_svg && fs.exists(file))
      out += "<img src=\"data:image/svg+xml;base64," + base64(fs.read(file)) + "\"";
    else
      out += html.substr(at, end + 1 - at);
  }
  out += html.substr(from);
  return out;
}

std::string markdown_page(const std::string& markdown, const std::string& title) {
  std::string body;
  // Tables on; raw HTML off, so a "<overlap>/d" in a table header is text, not a tag.
  const unsigned parser = MD_FLAG_TABLES | MD_FLAG_NOHTML;
  const int rc = md_html(
      markdown.data(), static_cast<MD_SIZE>(markdown.size()),
      [](const MD_CHAR* text, MD_SIZE size, void* sink) {
        static_cast<std::string*>(sink)->append(text, size);
      },
      &body, parser, 0);
  if (rc != 0) throw RunError("md4c could not render the report's Markdown");
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
         html_escape(title) +
         "</title><style>body{font-family:sans-serif;max-width:60em;margin:auto;"
         "padding:0 1em}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid "
         "#999;padding:2px 6px}img{max-width:100%}pre{overflow-x:auto}</style></head><body>\n" +
         body + "</body></html>\n";
}

}  // namespace granflow::workflow
