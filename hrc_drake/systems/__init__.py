"""The LeafSystems other than the levels, by kind: controller/, sensors/, operator/, references/,
signals/, plants/. Nothing here imports perception/, cells/ or experiments/."""
