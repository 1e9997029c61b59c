"""Publication output, GL-free: tiles of large images, streamed PNG, SVG and PDF stipples."""
