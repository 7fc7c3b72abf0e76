" .react reaction specs (reactc)
autocmd BufRead,BufNewFile *.react setfiletype react
