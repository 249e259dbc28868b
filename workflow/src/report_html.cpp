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
