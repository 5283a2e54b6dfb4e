"""The firmware's navigation: sensor sample records, the navigation filter and its health (docs/navigation.md)."""
