# Instancing: a 10 x 10 grid of one definition (a column with a ball on top), sharing one
# copy of the geometry; a group places a row with a different default material.
include: [common/studio.yaml]
camera: { position: [0, -14, 9], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 45 }
definitions:
  column:
    - cylinder: { base: [0, 0, 0], top: [0, 0, 0.8], radius: 0.15 }
    - sphere: { center: [0, 0, 1], radius: 0.22 }
      material: gold
  row:
    - { instance: column, transform: [ { translate: [-4.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [-3.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [-2.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [-1.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [-0.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [0.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [1.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [2.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [3.5, 0, 0] } ] }
    - { instance: column, transform: [ { translate: [4.5, 0, 0] } ] }
objects:
  - group:
      - { instance: row, transform: [ { translate: [0, -4.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, -3.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, -2.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, -1.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, -0.5, 0] } ] }
    material: red
  - group:
      - { instance: row, transform: [ { translate: [0, 0.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, 1.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, 2.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, 3.5, 0] } ] }
      - { instance: row, transform: [ { translate: [0, 4.5, 0] } ] }
    material: blue
