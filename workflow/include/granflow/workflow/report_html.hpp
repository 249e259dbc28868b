#pragma once
/// \file report_html.hpp
/// The report's HTML: its Markdown rendered by md4c (CommonMark with tables), raw HTML in
/// the text escaped, in a page of its own.
#include <string>

#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// A complete HTML page of \a markdown (UTF-8) with the title \a title (escaped).
std::string markdown_page(const std::string& markdown, const std::string& title);

/// RFC 4648 base64 of \a bytes (with padding).
std::string base64(const std::string& bytes);

/// \a html with every `<img src="figures/NAME.svg"` pointing into itself instead: the PNG
/// beside the SVG in \a dir/figures as a data: URI (the SVG when there is no PNG), so the
/// page works when copied alone. A figure with neither file keeps its link.
std::string embed_figures(const std::string& html, const std::string& dir, const FileSystem& fs);

/// \a text as Markdown that renders as itself: \\, `, *, [, ], < and | backslash-escaped
/// (CommonMark's punctuation escapes), so that "phi*_G ... phi*" stays text and a table
/// cell keeps its pipes. `_` is left alone: within a word (phi_G) it is never emphasis.
std::string markdown_text(const std::string& text);

/// \a text with &, <, >, " and ' as character references.
std::string html_escape(const std::string& text);

}  // namespace granflow::workflow
