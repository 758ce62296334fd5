# flight/node: targets land here
