"""Tables for the book: Markdown with a caption, numbers right-aligned."""
