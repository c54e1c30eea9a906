"""The non-destructive deformer stack every Marionette deformer kind plugs into."""
