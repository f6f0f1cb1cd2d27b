dance: {reference: samba}
robot: ../models/ginga_mini/ginga_mini.xml
gains:
  ? [a, b]
  : [1, 2]
? {x: 1}
: 2
