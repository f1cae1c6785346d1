"""sanding."""
