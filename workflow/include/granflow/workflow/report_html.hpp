#pragma once
/// \file report_html.hpp
/// The report's HTML: its Markdown rendered by md4c (CommonMark with tables), raw HTML in
/// the text escaped, in a page of its own.
#include <string>

namespace granflow::workflow {

/// A complete HTML page of \a markdown (UTF-8) with the title \a title (escaped).
std::string markdown_page(const std::string& markdown, const std::string& title);

/// \a text as Markdown that renders as itself: \\, `, *, [, ], < and | backslash-escaped
/// (CommonMark's punctuation escapes), so that "phi*_G ... phi*" stays text and a table
/// cell keeps its pipes. `_` is left alone: within a word (phi_G) it is never emphasis.
std::string markdown_text(const std::string& text);

/// \a text with &, <, >, " and ' as character references.
std::string html_escape(const std::string& text);

}  // namespace granflow::workflow
